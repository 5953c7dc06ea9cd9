"""The alias structure of a two-level design: which effects its runs cannot tell apart."""
from __future__ import annotations

from dataclasses import dataclass, field
from itertools import combinations

import numpy as np


@dataclass(frozen=True)
class AliasStructure:
    """Which effects a two-level design confounds.

    ``defining_relation``: the words equal to the identity (``I = ABCD``);
    ``resolution``: the shortest such word's length (None for a full factorial
    or a non-regular design); ``chains``: effects that share one column, main
    effects and two-factor interactions first (``A = BCD``); ``partial``:
    main effects correlated with a two-factor interaction neither 0 nor +-1
    (non-regular designs such as a 12-run Plackett-Burman), as (effect, other, r).
    """

    runs: int
    defining_relation: tuple = ()
    resolution: int | None = None
    chains: tuple = ()
    partial: tuple = field(default=())

    def to_dict(self) -> dict:
        return {"runs": self.runs, "defining_relation": list(self.defining_relation), "resolution": self.resolution,
                "chains": [list(c) for c in self.chains],
                "partial": [{"effect": a, "with": b, "r": r} for a, b, r in self.partial]}

    def summary(self) -> str:
        if not self.defining_relation and not self.partial:
            return "alias structure: no effect is aliased with another (a full factorial)"
        roman = {3: "III", 4: "IV", 5: "V", 6: "VI", 7: "VII"}
        res = roman.get(self.resolution, str(self.resolution)) if self.resolution else "non-regular"
        lines = [f"alias structure ({self.runs} factorial runs, resolution {res}):"]
        if self.defining_relation:
            lines.append("  I = " + " = ".join(self.defining_relation))
        lines += ["  " + " = ".join(c) for c in self.chains]
        if self.partial:
            lines.append(f"  partial aliases of main effects with two-factor interactions: {len(self.partial)}, "
                         "for example " + ", ".join(f"{a} ~ {b} (r = {r:+.3f})" for a, b, r in self.partial[:4]))
        return "\n".join(lines)


def alias_structure(coded: np.ndarray, symbols: list[str]) -> AliasStructure:
    """The alias structure of a two-level design's corner runs (centre runs are left out).

    Every effect (a product of factor columns; up to three-factor products when there are
    more than 10 factors) is compared with every other: equal columns, or columns of
    opposite sign (written ``-BCD``), are aliased.
    """
    X = np.asarray(coded, dtype=float)
    X = X[np.all(np.abs(np.abs(X) - 1) < 1e-9, axis=1)]
    n, k = X.shape
    top = k if k <= 10 else 3
    effects = [s for r in range(1, top + 1) for s in combinations(range(k), r)]
    name = {s: "".join(symbols[i] for i in s) for s in effects}
    col = {s: np.prod(X[:, list(s)], axis=1) for s in effects}
    words = [("-" if col[s][0] < 0 else "") + name[s] for s in effects if np.all(col[s] == col[s][0])]
    groups: dict = {}
    for s in effects:
        if np.all(col[s] == col[s][0]):
            continue
        sign = col[s][0]
        groups.setdefault(tuple(col[s] * sign), []).append((s, sign))
    chains = []
    for members in groups.values():
        if len(members) > 1 and len(members[0][0]) <= 2:
            lead_sign = members[0][1]
            chains.append(tuple(("-" if sign != lead_sign else "") + name[s] for s, sign in members))
    chains.sort(key=lambda c: (len(c[0].lstrip("-")), c[0]))
    partial = []
    if not words and n < 2 ** k:
        for i in range(k):
            for s in combinations(range(k), 2):
                r = float(X[:, i] @ col[s] / n)
                if i not in s and 1e-9 < abs(r) < 1 - 1e-9:
                    partial.append((symbols[i], name[s], r))
    resolution = min(len(w.lstrip("-")) for w in words) if words else None
    return AliasStructure(n, tuple(words), resolution, tuple(chains), tuple(partial))
