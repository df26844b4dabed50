"""`warpdem import liggghts IN_FILE --out DIR`: a LIGGGHTS input's materials and contact model as warpdem configs.

    warpdem import liggghts IN_FILE --out DIR [--types stem,leaf,steel] [--density R1,R2,...]
                            [--damping edem|restitution_exact] [--name imported] [--force] [--json]

Reads the `fix property/global` tables and the `pair_style gran` line of IN_FILE (warpdem's
own `liggghts_materials.in`, or a hand-written LIGGGHTS input; warpdem.io.liggghts_input says
what is read) and writes DIR/material/NAME.yaml, DIR/interaction/NAME.yaml and
DIR/contact/NAME.yaml in the formats of conf/. Run with them:

    warpdem run --config-dir DIR material=NAME interaction=NAME contact=NAME [experiment=...]

or copy the three files into conf/material, conf/interaction and conf/contact.

--types names the atom types in order (default: the names in warpdem's own fragment, else
type1, type2, ...); the shipped experiments build particles of stem and leaf on steel walls.
--density gives the density [kg/m^3] of each atom type in order (LIGGGHTS keeps density per
atom; default: the file's `set type T density` or particletemplate lines). --damping picks
how coefficientRestitution becomes warpdem's e (default: what warpdem's fragment says it
used, else edem: LIGGGHTS' own formula, e kept). Each assumption is printed as a note.

Exit status: 0 done, 2 bad input (one line `error: FILE, line N: ...`), 1 a failure at run time.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml

from warpdem.errors import ConfigError

DAMPINGS = ("edem", "restitution_exact")


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise ConfigError(f"{self.prog}: {message}")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="warpdem import liggghts", description="a LIGGGHTS input's materials and contact model "
                "as warpdem material, interaction and contact configs")
    p.add_argument("file", help="the LIGGGHTS input (e.g. liggghts_materials.in or in.script)")
    p.add_argument("--out", required=True, help="folder for material/NAME.yaml, interaction/NAME.yaml, contact/NAME.yaml")
    p.add_argument("--types", default=None, help="material names of the atom types in order, comma-separated")
    p.add_argument("--density", default=None, help="density [kg/m^3] of each atom type in order, comma-separated")
    p.add_argument("--damping", default=None, choices=DAMPINGS, help="warpdem damping the restitutions are for")
    p.add_argument("--name", default="imported", help="the config option name (default: imported)")
    p.add_argument("--force", action="store_true", help="replace existing files of that name")
    p.add_argument("--json", action="store_true", help="print what was written as JSON")
    return p


def _floats(field: str, text: str) -> list[float]:
    import math

    out = []
    for item in text.split(","):
        try:
            v = float(item)
        except ValueError:
            raise ConfigError(f"{field} = {text!r}: {item!r} is not a number; allowed: comma-separated numbers") from None
        if not math.isfinite(v) or v <= 0:
            raise ConfigError(f"{field} = {text!r}: {item!r} is outside the allowed range (0, inf)")
        out.append(v)
    return out


def render(section: str, cfg: dict, header: list[str]) -> str:
    """A config file like those in conf/: comments, `_target_`, `name`, one line per entry."""
    lines = [f"# {h}" for h in header]
    lines += [f"_target_: {cfg['_target_']}", f"name: {cfg['name']}"]
    for key, value in cfg.items():
        if key in ("_target_", "name"):
            continue
        if isinstance(value, dict):
            flow = yaml.safe_dump(value, default_flow_style=True, sort_keys=False, width=10 ** 6).strip()
            lines.append(f"{key}: {flow}")
        else:
            lines.append(yaml.safe_dump({key: value}, default_flow_style=False, sort_keys=False).strip())
    text = "\n".join(lines) + "\n"
    if yaml.safe_load(text) != cfg:   # what is written reads back as the values, to the bit
        raise RuntimeError(f"the {section} config does not read back as written")
    return text


def run(argv: list[str]) -> int:
    from warpdem.fileio import atomic_write_text, check_input_file, check_path_name
    from warpdem.io.liggghts_input import read_input, to_warpdem

    a = _parser().parse_args(argv)
    path = check_input_file("IN_FILE", a.file)
    name = check_path_name("--name", a.name)
    if name.lower() in ("null", "none", "nan", "inf", "true", "false"):
        raise ConfigError(f"--name = {name!r}: Hydra reads it as a value; allowed: another name")
    types = [t.strip() for t in a.types.split(",")] if a.types is not None else None
    dens = _floats("--density", a.density) if a.density is not None else None
    parsed = read_input(path)
    res = to_warpdem(parsed, types=types, densities=dens, damping=a.damping, name=name)
    out = Path(a.out)
    targets = {s: out / s / f"{name}.yaml" for s in ("material", "interaction", "contact")}
    existing = [str(p) for p in targets.values() if p.exists()]
    if existing and not a.force:
        raise ConfigError(f"--out: {', '.join(existing)} exist; allowed: another --out or --name, or --force to replace")
    src = path.name
    headers = {
        "material": [f"Imported from the LIGGGHTS input {src} (warpdem import liggghts): atom types "
                     + ", ".join(f"{i + 1}={t}" for i, t in enumerate(res["types"])) + ".",
                     "G = E / (2 (1 + nu)) from its youngsModulus and poissonsRatio; densities from "
                     + ("--density" if dens is not None else "the file") + "."],
        "interaction": [f"Imported from the LIGGGHTS input {src} (warpdem import liggghts): its pair tables"
                        + (", rolling friction between particle types halved (cdt's R_eff lever)"
                           if res["contact"]["rolling"]["_target_"].endswith("RollingTypeA") else "")
                        + (", restitution converted for damping restitution_exact"
                           if res["contact"]["damping"] == "restitution_exact" else "") + "."],
        "contact": [f"Imported from the LIGGGHTS input {src} (warpdem import liggghts): pair_style gran "
                    + res["contact_summary"] + "."],
    }
    texts = {s: render(s, res[s], headers[s]) for s in targets}
    for s, p in targets.items():
        atomic_write_text(p, texts[s])
    command = (f"warpdem run --config-dir {out.resolve()} material={name} interaction={name} contact={name}")
    if a.json:
        print(json.dumps({"files": {s: str(p) for s, p in targets.items()}, "types": res["types"],
                          "walls": res["walls"], "contact": res["contact_summary"], "notes": res["notes"],
                          "run": command}, indent=2))
        return 0
    print(f"[import] {path.name}: {len(res['types'])} atom types ("
          + ", ".join(f"{i + 1}={t}" for i, t in enumerate(res["types"])) + f"); pair_style gran {res['contact_summary']}")
    for s, p in targets.items():
        print(f"[import] wrote {p}")
    for note in res["notes"]:
        print(f"[import] note: {note}")
    print(f"[import] run with: {command}")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if argv else 2
    if argv[0] != "liggghts":
        raise ConfigError(f"warpdem import: {argv[0]!r} is not a format; allowed: liggghts")
    if len(argv) > 1 and argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    return run(argv[1:])


if __name__ == "__main__":
    from warpdem.cli_errors import guarded

    sys.exit(guarded(lambda: main()))
