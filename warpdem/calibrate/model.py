"""The model a calibration simulates, read from the app's resolved config: the scale, its
stiffness cap, the moduli after the cap, the contact sub-models and the damping; and the check,
before any run, that no DOE factor is one the cap makes inert.

Everything here reads config values as data (numbers and names); nothing is instantiated.
Pure Python + PyYAML; the app's config is composed by the app itself (`APP --cfg job --resolve`),
so any app that follows warpdem.calibrate.protocol is read the same way.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import yaml

from warpdem.errors import ConfigError
from warpdem.stiffness import CAP_EXEMPT, simulated_shear_modulus

#: config class name of each sub-model -> (what it is, LIGGGHTS pair_style keyword(s))
SUB_MODELS = {
    "HertzNormal": ("Hertz", "model hertz"),
    "MindlinTangential": ("Mindlin no-slip with history and Coulomb cap", "tangential history"),
    "NullTangential": ("frictionless", "tangential no_history"),
    "RollingTypeA": ("type A, constant directional torque (EDEM standard)", "rolling_friction cdt"),
    # LIGGGHTS `epsd` (not `epsd2`, whose k_r comes from k_t and which has no viscous damping):
    # k_r = 2.25 k_n mu_r^2 R*^2 with the viscous damping eta_r, as warpdem's type C
    "RollingTypeC": ("type C, elastic-plastic spring-dashpot (Ai et al. 2011)", "rolling_friction epsd"),
    "NullRolling": ("none", ""),
    "SJKRCohesion": ("simplified JKR", "cohesion sjkr"),
    "NullCohesion": ("none", ""),
}
DAMPING = {
    "restitution_exact": "beta from e inverted for the clamped Hertz dashpot, so a binary collision "
                         "rebounds at exactly e (warpdem.engine.damping)",
    "edem": "beta = ln e / sqrt(ln^2 e + pi^2), the EDEM/LIGGGHTS formula",
}
COMPOSE_TIMEOUT_S = 300


def app_command(app: dict) -> list[str]:
    return [str(a) for a in (app.get("command") or [sys.executable, "-m", app["module"]])]


def compose_app_config(app: dict, cwd: str | None = None) -> dict:
    """The app's resolved job config with its fixed overrides (`APP --cfg job --resolve`)."""
    overrides = [str(o) for o in app.get("overrides", [])]
    cmd = app_command(app) + ["--cfg", "job", "--resolve"] + overrides
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd or None, timeout=COMPOSE_TIMEOUT_S)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise ConfigError(f"app {app.get('name')!r}: its config could not be composed ({exc})") from None
    if r.returncode != 0:
        tail = (r.stderr or r.stdout).strip().splitlines()[-3:]
        raise ConfigError(f"app {app.get('name')!r}: app.overrides = {overrides} do not compose: "
                          + " | ".join(tail))
    try:
        cfg = yaml.safe_load(r.stdout)
    except yaml.YAMLError as exc:
        raise ConfigError(f"app {app.get('name')!r}: `--cfg job` printed no YAML ({exc})") from None
    return cfg if isinstance(cfg, dict) else {}


def _number(where: str, v) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise ConfigError(f"{where} = {v!r} is not a finite number")
    return float(v)


def materials_of(cfg: dict) -> dict[str, dict]:
    """The material sections (a dict per material; `_target_`/`name` keys left out)."""
    return {k: v for k, v in (cfg.get("material") or {}).items() if isinstance(v, dict)}


def shear_modulus_of(name: str, m: dict) -> float:
    """G [Pa] as the engine derives it: given, or E / (2 (1 + nu))."""
    nu = _number(f"material.{name}.poisson_ratio", m.get("poisson_ratio"))
    if m.get("shear_modulus") is not None:
        return _number(f"material.{name}.shear_modulus", m["shear_modulus"])
    return _number(f"material.{name}.youngs_modulus", m.get("youngs_modulus")) / (2.0 * (1.0 + nu))


def stiffness_cap_of(cfg: dict) -> float | None:
    cap = (cfg.get("scale") or {}).get("stiffness_cap")
    return None if cap is None else _number("scale.stiffness_cap", cap)


def _class_name(node) -> str | None:
    if isinstance(node, dict) and isinstance(node.get("_target_"), str):
        return node["_target_"].rsplit(".", 1)[-1]
    return None


def describe_model(cfg: dict) -> dict:
    """What the card records about the simulated model; sections the app's config lacks (a
    toy objective has no scale or contact) are None."""
    scale = cfg.get("scale") if isinstance(cfg.get("scale"), dict) else None
    cap = stiffness_cap_of(cfg)
    moduli = {}
    for name, m in materials_of(cfg).items():
        nu = _number(f"material.{name}.poisson_ratio", m.get("poisson_ratio"))
        g = shear_modulus_of(name, m)
        g_sim = simulated_shear_modulus(name, g, cap)
        # simulated first (what the fitted values belong to), the configured (measured) ones beside
        moduli[name] = {"shear_modulus": g_sim, "youngs_modulus": 2.0 * g_sim * (1.0 + nu), "poisson_ratio": nu,
                        "capped": g_sim != g, "configured_shear_modulus": g,
                        "configured_youngs_modulus": 2.0 * g * (1.0 + nu)}
    contact = cfg.get("contact") if isinstance(cfg.get("contact"), dict) else None
    sub = None
    if contact is not None:
        sub = {}
        for part in ("normal", "tangential", "rolling", "cohesion"):
            cls = _class_name(contact.get(part))
            sub[part] = {"model": cls, "description": SUB_MODELS.get(cls, ("unknown", ""))[0]}
            params = {k: v for k, v in (contact.get(part) or {}).items() if k != "_target_"}
            if params:
                sub[part]["parameters"] = params
    effects = sorted((cfg.get("effects") or {}).keys()) if isinstance(cfg.get("effects"), dict) else []
    damping = contact.get("damping") if contact else None
    return {
        "scale": scale.get("name") if scale else None,
        "stiffness_cap": cap,
        "stiffness_cap_note": (None if cap is None else
                               f"particle shear moduli above {cap:g} Pa were simulated at {cap:g} Pa "
                               f"(materials {sorted(CAP_EXEMPT)} never capped); the fitted values belong "
                               "to these simulated moduli"),
        "simulated_moduli": moduli,
        "contact": None if contact is None else {"name": contact.get("name"), **sub},
        "damping": None if damping is None else {"model": damping, "description": DAMPING.get(damping, "unknown")},
        "effects": effects,
    }


# -- factors a cap makes inert ----------------------------------------------------------------
def _modulus_factor(path: str) -> tuple[str, str] | None:
    """(material, "shear_modulus" | "youngs_modulus") for a factor path on a modulus."""
    parts = path.split(".")
    if len(parts) == 3 and parts[0] == "material" and parts[2] in ("shear_modulus", "youngs_modulus"):
        return parts[1], parts[2]
    return None


def _shipped(conf_dir: Path, group: str):
    """(name, mapping) of each shipped option of a config group; unreadable ones are skipped
    (these only suggest alternatives in an error message)."""
    for f in sorted((conf_dir / group).glob("*.yaml")):
        try:
            doc = yaml.safe_load(f.read_text()) or {}
        except (OSError, yaml.YAMLError):
            continue
        if isinstance(doc, dict):
            yield f.stem, doc


def scales_keeping(level: float, conf_dir: Path) -> list[str]:
    """Shipped scales (conf/scale/*.yaml) whose cap leaves a shear modulus `level` as it is."""
    keep = []
    for name, doc in _shipped(conf_dir, "scale"):
        cap = doc.get("stiffness_cap")
        if cap is None or (isinstance(cap, (int, float)) and cap >= level):
            keep.append(name)
    return keep


def capped_factors(space, cfg: dict) -> tuple[list[dict], list[dict]]:
    """The factors on a material modulus that the config's stiffness cap reaches: (inert, partly).
    Inert: both levels simulate the same modulus; partly: the high level is capped (the factor
    still varies, over a shorter range than its levels say). Each a dict with the numbers."""
    cap = stiffness_cap_of(cfg)
    if cap is None:
        return [], []
    mats = materials_of(cfg)
    inert, partly = [], []
    for f in space:
        target = _modulus_factor(f.path)
        if target is None or target[0] in CAP_EXEMPT:
            continue
        material, key = target
        if key == "shear_modulus":
            g_low, g_high = f.low, f.high
        else:
            nu = _number(f"material.{material}.poisson_ratio", (mats.get(material) or {}).get("poisson_ratio"))
            g_low, g_high = f.low / (2 * (1 + nu)), f.high / (2 * (1 + nu))
        s_low, s_high = (simulated_shear_modulus(material, g, cap) for g in (g_low, g_high))
        info = {"factor": f, "material": material, "cap": cap, "low": (s_low, g_low), "high": (s_high, g_high)}
        if s_low == s_high:
            inert.append(info)
        elif s_high != g_high:
            partly.append(info)
    return inert, partly


#: factor parameter -> (contact part, the sub-models that leave it without effect)
SUB_MODEL_PARAMETERS = {
    "cohesion_energy_density": ("cohesion", {"NullCohesion"}),
    "rolling_friction": ("rolling", {"NullRolling"}),
    "static_friction": ("tangential", {"NullTangential"}),
}


def contacts_using(part: str, inert_models: set[str], conf_dir: Path) -> list[str]:
    """Shipped contact choices (conf/contact/*.yaml) whose `part` sub-model is not one of inert_models."""
    keep = []
    for name, doc in _shipped(conf_dir, "contact"):
        cls = _class_name(doc.get(part))
        if cls is not None and cls not in inert_models:
            keep.append(name)
    return keep


def sub_model_inert_factors(space, cfg: dict, conf_dir: Path) -> list[tuple[str, str, str]]:
    """(factor name, message, the reason in a few words) for each factor whose parameter the app's contact sub-models never
    read: a cohesion energy density under NullCohesion, a rolling friction under NullRolling, a
    sliding friction under NullTangential, a rolling damping ratio of a model other than type C.
    An app config without a `contact` section (a toy objective) has nothing to check."""
    contact = cfg.get("contact")
    if not isinstance(contact, dict):
        return []
    out = []
    for f in space:
        parts = f.path.split(".")
        if len(parts) == 3 and parts[0] == "interaction" and parts[2] in SUB_MODEL_PARAMETERS:
            part, inert_models = SUB_MODEL_PARAMETERS[parts[2]]
        elif f.path == "contact.rolling.damping_ratio":
            part = "rolling"
            inert_models = {"RollingTypeA", "NullRolling"}   # only type C has a rolling dashpot
        else:
            continue
        cls = _class_name(contact.get(part))
        if cls not in inert_models:
            continue
        keep = contacts_using(part, inert_models, conf_dir)
        short = f"contact={contact.get('name')} uses contact.{part} = {cls}, which never reads {parts[-1]}"
        out.append((f.name, f"factor {f.name} ({f.path}) cannot act: contact={contact.get('name')} uses "
                            f"contact.{part} = {cls}, which never reads {parts[-1]}, so every run simulates the "
                            "same contact. To keep the factor choose "
                            + (" or ".join(f"contact={c}" for c in keep) if keep else f"a contact.{part} model that uses it")
                            + "; or leave it out of this app's screening with app.omit_factors=[" + f.name + "]",
                    short))
    return out


def materials_in_play(cfg: dict) -> tuple[set[str], set[str]] | None:
    """(materials of the experiment's particles, materials of its walls / plate), read from the
    resolved config (experiment.particles or .particle -> shapes.NAME.material; experiment.
    wall_material or .partner); None where the config does not say (a toy objective)."""
    exp, shapes = cfg.get("experiment"), cfg.get("shapes")
    if not isinstance(exp, dict) or not isinstance(shapes, dict):
        return None
    names = exp.get("particles") if exp.get("particles") is not None else [exp.get("particle")]
    if not isinstance(names, list) or not names:
        return None
    particles = set()
    for n in names:
        shape = shapes.get(n) if isinstance(n, str) else None
        if not isinstance(shape, dict) or not isinstance(shape.get("material"), str):
            return None
        particles.add(shape["material"])
    walls = {w for w in (exp.get("wall_material"), exp.get("partner")) if isinstance(w, str)}
    return particles, walls


def unused_material_factors(space, cfg: dict) -> list[tuple[str, str, str]]:
    """(factor name, message, the reason in a few words) for each factor on a material no body of the experiment is made of,
    or on a pair of materials that never touch (one of them absent, or two wall materials)."""
    play = materials_in_play(cfg)
    if play is None:
        return []
    particles, walls = play
    present = particles | walls
    exp = (cfg.get("experiment") or {}).get("_target_", "the experiment").rsplit(".", 1)[-1]
    where = (f"in {exp} the particles are of {sorted(particles)} and the walls of {sorted(walls)}"
             + "; set experiment.particles / experiment.particle to include the material, or")
    out = []
    mats = set(materials_of(cfg))
    for f in space:
        parts = f.path.split(".")
        if len(parts) != 3 or parts[0] not in ("material", "interaction"):
            continue
        if parts[0] == "material":
            if parts[1] in present:
                continue
            why = f"no body is made of {parts[1]}"
        else:
            pair = next(((a, parts[1][len(a) + 1:]) for a in sorted(mats)
                         if parts[1].startswith(a + "_") and parts[1][len(a) + 1:] in mats), None)
            if pair is None:
                continue
            a, b = pair
            if {a, b} <= present and ({a, b} & particles):
                continue
            why = (f"no {a}-{b} contact happens" + (" (walls never touch walls)" if {a, b} <= walls else ""))
        out.append((f.name, f"factor {f.name} ({f.path}) cannot act: {why}: {where} leave the factor out of "
                            f"this app's screening with app.omit_factors=[{f.name}]", why))
    return out


def config_value(cfg: dict, path: str):
    """The value at a dotted path of a plain config dict (None where absent)."""
    node = cfg
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def inert_factor_message(info: dict, scale: str | None, conf_dir: Path, omit_key: str) -> str:
    f, cap = info["factor"], info["cap"]
    high_g = info["high"][1]
    keep = scales_keeping(high_g, conf_dir)
    units = f" {f.units}" if f.units else ""
    levels = f"levels {f.low:g} and {f.high:g}{units}"
    if f.path.endswith("youngs_modulus"):
        levels += f", shear modulus {info['low'][1]:g} and {high_g:g} Pa"
    return (f"factor {f.name} ({f.path}, {levels}) is inert at scale={scale}: its stiffness_cap = {cap:g} Pa "
            f"caps the {info['material']} shear modulus to {cap:g} Pa at both levels, so every run simulates "
            f"the same {info['material']}. To keep the factor use "
            + "".join(f"scale={s} or " for s in keep)
            + f"scale.stiffness_cap >= {high_g:g} (the factor's high level); or leave it out of this app's "
            f"screening with {omit_key}=[{f.name}]")


def check_factors(full_space, omitted: list[str], app_cfg: dict, conf_dir: Path) -> tuple[dict, list[str]]:
    """Before any run: the model the app simulates (describe_model) and the notes to print; a
    factor that cannot act (its levels capped to one modulus, a parameter its sub-model never
    reads, a material or a pair of materials no contact of the experiment involves) and that app.omit_factors does not list is a ConfigError naming the factor, why, and
    what would keep it. A factor the cap only shortens, or one the app omits, is a note."""
    model = describe_model(app_cfg)
    scale = model["scale"]
    inert, partly = capped_factors(full_space, app_cfg)
    errors = [(i["factor"].name, inert_factor_message(i, scale, conf_dir, "app.omit_factors"),
               f"at scale={scale} the stiffness_cap = {model['stiffness_cap']:g} Pa makes its levels "
               f"{i['factor'].low:g} and {i['factor'].high:g} simulate the same") for i in inert]
    errors += sub_model_inert_factors(full_space, app_cfg, conf_dir)
    errors += unused_material_factors(full_space, app_cfg)
    refused = [msg for name, msg, _ in errors if name not in omitted]
    if refused:
        raise ConfigError("; ".join(refused))
    reasons = {name: why for name, _, why in errors}
    notes = []
    for n in omitted:
        f = full_space[n]
        why = reasons.get(n, f"it can act at scale={scale}; remove it from app.omit_factors to screen it")
        notes.append(f"factor {n} ({f.path}) is not screened (app.omit_factors): {why}; the runs keep "
                     f"the app config's value, {config_value(app_cfg, f.path)!r}")
    for i in partly:
        f = i["factor"]
        if f.name in omitted:
            continue
        notes.append(f"factor {f.name} ({f.path}): at scale={scale} shear moduli above {i['cap']:g} Pa are "
                     f"simulated at {i['cap']:g} Pa, so its high level {f.high:g} simulates {i['high'][0]:g} Pa; "
                     "the report's real levels are the requested ones")
    return model, notes
