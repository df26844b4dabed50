"""The Effect plugin interface and the registry of effect classes by config name."""

from __future__ import annotations

from warpdem.errors import ConfigError, check_range

#: config name -> Effect subclass (filled by `register`)
EFFECTS: dict[str, type] = {}


def register(cls):
    EFFECTS[cls.name] = cls
    return cls


def effect_names() -> list[str]:
    return sorted(EFFECTS)


class Effect:
    """One candidate effect at a strength.

    Class attributes: name (the conf/effect option), unit of the strength, strength_range
    (low, high) allowed, typical (a strength of the order the diagnosis should resolve; its
    finite-difference step is a fraction of it).
    """

    name = "effect"
    unit = "1"
    strength_range: tuple[float, float | None] = (0.0, None)
    typical = 1.0

    def __init__(self, strength: float = 0.0):
        lo, hi = self.strength_range
        self.strength = check_range(f"effect.{self.name}.strength", strength, lo, hi)

    @property
    def active(self) -> bool:
        return self.strength != 0.0

    # hooks: each returns its input unchanged at strength 0
    def apply_materials(self, mt) -> None:
        """Modify the MaterialTable in place."""

    def apply_shapes(self, spec, shapes: list, ctx) -> list:
        """[(ClumpShape, probability)] -> the same for this particle type."""
        return shapes

    def apply_contact(self, contact):
        """ContactConfig -> ContactConfig (a copy when changed)."""
        return contact

    def describe(self) -> dict:
        return {"effect": self.name, "strength": self.strength, "unit": self.unit}


def check_pairs(name: str, pairs) -> list[str]:
    if pairs is None:
        return []
    if isinstance(pairs, str):
        pairs = [pairs]
    out = []
    for p in pairs:
        if not isinstance(p, str) or "_" not in p:
            raise ConfigError(f"effect.{name}.pairs entry {p!r} is not of the form <material>_<material>")
        out.append(p)
    return out


def strength_meaning(name: str, strength, settings: dict | None = None) -> dict | None:
    """What effect `name` at `strength` (with its settings {key: value}) is in a lab's terms
    (e.g. polydispersity's CV by number and by mass), or None where the strength is all there
    is to say."""
    cls = EFFECTS.get(name)
    if cls is None or strength is None or not hasattr(cls, "strength_meaning"):
        return None
    return cls(strength, **dict(settings or {})).strength_meaning()
