"""Derivations written once against the back-end interface (`rdm.symbolic`).

Each public function takes a `Chain` (the robot as modified-DH joints with link parameters about the
frame origins) and a back-end, creates its inputs, and returns ``(inputs, outputs, doc)`` lists of
``(name, [scalars], doc)``; `rdm.derive.functions` lists them with their C signatures.
"""
