"""Read a twin case's fitted point and its truth at every seed the study has (replicate and noise
seeds), without the control variate: is the fit's lead over the truth the data's or the seeds'?

    python tools/gap_check_seeds.py CASES.yaml STUDY_OUT_DIR CASE TRUE_STRENGTH

STUDY_OUT_DIR is a `gap validate --out` folder (its simulations/ cache and CASE/diagnosis.json,
CASE/measurements.yaml). Prints, for the fit and for the truth (base parameters, TRUE_STRENGTH),
the calibration rows' chi2 with the all-seed means (sigma^2 = sigma_real^2 + sd^2 / seeds) and
as the diagnosis read it (replicate-seed means with the control variate). The missing seeds are
simulated (two worker processes). It explains the bench twin study's velocity-restitution
strengths on vr_double_a and vr_double_b (docs/gap-validation.md).
"""
import json, sys
import numpy as np
from pathlib import Path
from warpdem.gap.validate import load_cases, make_setup
from warpdem.gap.diagnose import Evaluator, build_rows
from warpdem.measure.records import load_records

def main():
    cases, outdir, case, truth_s = sys.argv[1], Path(sys.argv[2]), sys.argv[3], float(sys.argv[4])
    data = load_cases(cases)
    setup = make_setup(data, scale="bench", jobs=2)
    setup.simulator.use_disk_cache(outdir / "simulations")
    d = json.loads((outdir / case / "diagnosis.json").read_text())
    recs = load_records(outdir / case / "measurements.yaml")
    heldout = [dict(x["condition"]) for x in data["design"] if x.get("heldout")]
    rows, _ = build_rows(recs, heldout)
    ev = Evaluator(setup, rows)
    ev.deterministic = {(r.experiment, tuple(sorted(r.condition.items()))) for r in rows if r.experiment == "incline_sliding"}
    cal = np.array([not r.heldout for r in rows])
    real = np.array([r.value for r in rows]); sr = np.array([r.sigma for r in rows])
    sd = np.array(d["noise"]["sim_sd"]); off = np.array(d["noise"]["base_offset"]); dsd = np.array(d["noise"]["difference_sd"])
    seeds = list(setup.seeds) + list(setup.noise_seeds)
    eff = d["added_effect"]
    fit = d["fits"][eff]
    pts = [("fit", fit["theta"], fit["strength"]), ("truth", d["theta_base"], truth_s)]
    ev.prefetch([(th, {eff: s}, k) for _, th, s in pts for k in seeds])
    sig15 = np.sqrt(sr**2 + sd**2 / len(seeds))
    sig_cv = np.sqrt(sr**2 + sd**2 / len(seeds) + dsd**2 / len(setup.seeds))
    for name, th, s in pts:
        ys = np.array([ev(th, {eff: s}, k) for k in seeds])
        y15, y3 = ys.mean(axis=0), ys[:3].mean(axis=0)
        c15 = np.sum(((y15 - real) / sig15)[cal] ** 2)
        ccv = np.sum(((y3 - (real - off)) / sig_cv)[cal] ** 2)
        h15 = np.nansum(((y15 - real) / sig15)[~cal] ** 2)   # (a reading some seed cannot give is left out)
        print(f"{case} {name:5s} strength {s:.3e}: chi2 with {len(seeds)}-seed means {c15:6.2f} (held out {h15:6.2f}); "
              f"as the diagnosis reads it (3 seeds + control variate) {ccv:6.2f}")
    setup.simulator.close()


if __name__ == "__main__":
    main()
