"""`rdm sweep impedance-selection`: the force-controlled axis of Sec. 6.3.1.3 over m^d / b^d choices
(H6-2, H6-3: the force loop's response for a design m^d, b^d; THESIS-SPEC D.3), on the Chapter 6
test case `ch6-force-tracking` (Fig. 6.4: approach and press 20 N on the board, then slide, REDIESTRO's
dynamic plant, 7.81 Hz JR3 filter). Every figure is that scenario's `force_response` measure
(runtime/scenarios/ch6.py): the response time from first contact into the 2 % band (Q-44), its
ideal (6.3.3) for the scenario's contact and for the thesis' design k_e = 10^4 N/m, the overshoot,
the static error and the sliding segment's force error. The report plots them over (m, b) and names
the fastest point whose overshoot stays within 5 % of the desired force.
"""
from __future__ import annotations

OVERSHOOT = 0.05            # the best point's overshoot limit, a fraction of the desired force
PANELS = (("response_time_s", "response time [s] (2 %, from contact)"),
          ("expected_response_time_s", "ideal (6.3.3) response time [s]"),
          ("overshoot_n", "overshoot [N]"),
          ("sliding_max_force_error_n", "sliding: max |F - F^d| [N]"))


def report(cols: list, data: list, spec, out) -> dict:
    from .table import pyplot, save_figure
    ix = {c: i for i, c in enumerate(cols)}
    pm, pb = spec.parameters[0], spec.parameters[1]
    done = [r for r in data if r[ix["status"]] == "done"]
    fd = next((abs(r[ix["desired_force_n"]]) for r in done if r[ix["desired_force_n"]] is not None), None)
    ok = [r for r in done if r[ix["response_time_s"]] is not None and fd is not None
          and r[ix["overshoot_n"]] <= OVERSHOOT * fd]
    best = min(ok, key=lambda r: r[ix["response_time_s"]], default=None)
    extra = {"overshoot_limit_n": None if fd is None else OVERSHOOT * fd,
             "best": None if best is None else {c: best[ix[c]] for c in (pm, pb, "response_time_s", "overshoot_n",
                                                                        "expected_response_time_s")}}
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(10.5, 7.8))
    label_m, label_b = pm.split(",")[0], pb.split(",")[0]
    for ax, (col, label) in zip(axes.ravel(), PANELS):
        pts = [(r[ix[pm]], r[ix[pb]], r[ix[col]]) for r in done if r[ix[col]] is not None]
        if pts:
            sc = ax.scatter([p[0] for p in pts], [p[1] for p in pts], c=[p[2] for p in pts], s=90, cmap="viridis")
            fig.colorbar(sc, ax=ax).set_label(label, fontsize=8)
            for p in pts:
                ax.annotate(f"{p[2]:.3g}", (p[0], p[1]), fontsize=6, xytext=(4, 4), textcoords="offset points")
        faults = [(r[ix[pm]], r[ix[pb]]) for r in data if r[ix["status"]] != "done"]
        if faults:
            ax.scatter(*zip(*faults), marker="x", c="tab:red", s=60, label=f"failed ({len(faults)})")
            ax.legend(fontsize=7)
        if best is not None:
            ax.scatter([best[ix[pm]]], [best[ix[pb]]], marker="o", s=220, facecolors="none", edgecolors="tab:red")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"{label_m} [kg]", fontsize=8)
        ax.set_ylabel(f"{label_b} [N s/m]", fontsize=8)
        ax.set_title(label, fontsize=9)
        ax.grid(alpha=0.3, which="both")
    fig.suptitle(f"{spec.study}: {spec.description} (circled: fastest with overshoot <= "
                 f"{OVERSHOOT * 100:g} % of |F^d|)", fontsize=9)
    extra["plots"] = [save_figure(fig, out / f"{spec.study}.png")]
    return extra
