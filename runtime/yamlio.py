"""YAML with line numbers, so a bad scenario or task file gets a one-line error naming line and field."""
from __future__ import annotations

import math

import yaml

from rdm.errors import RdmInputError, read_text, yaml_error


class Doc:
    """A decoded YAML document: `data` (plain dicts/lists/scalars) and the line of every field."""

    def __init__(self, data, lines: dict, source: str):
        self.data, self.lines, self.source = data, lines, source

    def line(self, path: tuple) -> int | None:
        while path and path not in self.lines:
            path = path[:-1]
        return self.lines.get(path)

    def fail(self, path: tuple, problem: str):
        raise RdmInputError(field_name(path, self.line(path)), problem, self.source)


def field_name(path: tuple, line: int | None) -> str:
    name = ""
    for p in path:
        name += f"[{p}]" if isinstance(p, int) else (f".{p}" if name else str(p))
    name = name or "document"
    return f"line {line}: {name}" if line else name


def parse(text: str, source: str) -> Doc:
    try:
        loader = yaml.SafeLoader(text)
        try:
            node = loader.get_single_node()
            lines: dict = {}
            data = _convert(loader, node, (), lines, source) if node is not None else None
        finally:
            loader.dispose()
    except yaml.YAMLError as e:
        raise yaml_error(e, source) from None
    return Doc(data, lines, source)


def load(path) -> Doc:
    return parse(read_text(path), str(path))


def _convert(loader, node, path, lines, source):
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out = {}
        for kn, vn in node.value:
            k = loader.construct_object(kn, deep=True)
            if not isinstance(k, (str, int)):
                raise RdmInputError(field_name(path, kn.start_mark.line + 1), f"unsupported key {k!r}", source)
            if k in out:
                raise RdmInputError(field_name(path + (k,), kn.start_mark.line + 1), "duplicate key", source)
            out[k] = _convert(loader, vn, path + (k,), lines, source)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_convert(loader, v, path + (i,), lines, source) for i, v in enumerate(node.value)]
    return loader.construct_object(node, deep=True)


class Fields:
    """Typed access to one mapping of a Doc, errors reported with line and dotted field path."""

    def __init__(self, doc: Doc, path: tuple = (), allowed=None, required=()):
        self.doc, self.path = doc, path
        obj = doc.data
        for p in path:
            if isinstance(obj, dict):
                obj = obj.get(p)
            elif isinstance(obj, list) and isinstance(p, int) and p < len(obj):
                obj = obj[p]
            else:
                obj = None
        if obj is None:
            obj = {}
        if not isinstance(obj, dict):
            doc.fail(path, f"expected a mapping, got {type(obj).__name__}")
        self.obj = obj
        if allowed is not None:
            for k in obj:
                if k not in allowed:
                    doc.fail(path + (k,), f"unknown key (allowed: {', '.join(sorted(allowed))})")
        for k in required:
            if k not in obj:
                doc.fail(path + (k,), "missing")

    def has(self, key) -> bool:
        return key in self.obj and self.obj[key] is not None

    def fail(self, key, problem):
        self.doc.fail(self.path + ((key,) if key is not None else ()), problem)

    def sub(self, key, allowed=None, required=()) -> "Fields":
        return Fields(self.doc, self.path + (key,), allowed, required)

    def number(self, key, default=None, *, minimum=None, maximum=None, positive=False, integer=False):
        v = self.obj.get(key)
        if v is None:
            if default is None:
                self.fail(key, "missing")
            return default
        return check_number(v, lambda p: self.fail(key, p), minimum=minimum, maximum=maximum,
                            positive=positive, integer=integer)

    def boolean(self, key, default):
        v = self.obj.get(key, default)
        if not isinstance(v, bool):
            self.fail(key, f"expected true or false, got {v!r}")
        return v

    def string(self, key, default=None, choices=None):
        v = self.obj.get(key, default)
        if v is None:
            self.fail(key, "missing")
        if not isinstance(v, str):
            self.fail(key, f"expected a string, got {v!r}")
        if choices is not None and v not in choices:
            self.fail(key, f"must be one of {', '.join(map(str, choices))}, got {v!r}")
        return v

    def vector(self, key, n, default=None, **kw):
        v = self.obj.get(key)
        if v is None:
            if default is None:
                self.fail(key, "missing")
            return list(default)
        if isinstance(v, (int, float)) and not isinstance(v, bool) and kw.pop("broadcast", False):
            v = [v] * n
        kw.pop("broadcast", None)
        if not isinstance(v, list):
            self.fail(key, f"expected a list of {n} numbers, got {v!r}")
        if len(v) != n:
            self.fail(key, f"expected {n} numbers, got {len(v)}")
        out = []
        for i, x in enumerate(v):
            out.append(check_number(x, lambda p, i=i: self.doc.fail(self.path + (key, i), p), **kw))
        return out


def check_number(v, fail, *, minimum=None, maximum=None, positive=False, integer=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        fail(f"expected a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        fail(f"must be finite, got {v!r}")
    if positive and v <= 0:
        fail(f"must be > 0, got {v:g}")
    if minimum is not None and v < minimum:
        fail(f"must be >= {minimum:g}, got {v:g}")
    if maximum is not None and v > maximum:
        fail(f"must be <= {maximum:g}, got {v:g}")
    if integer and v != int(v):
        fail(f"must be an integer, got {v:g}")
    return v
