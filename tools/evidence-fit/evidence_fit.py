#!/usr/bin/env python3
"""The evidence model against a real drive's true range errors (docs/calibration.md).

errors  Per-satellite real range error of a drive with ground truth: the pseudorange
        (libRSF `pseudorange3` rows: satellite clock and atmosphere already removed, the
        satellite's ECEF position) less the geometric range from the true position (with
        the Earth's rotation during the flight) less a per-epoch receiver clock per
        constellation. The clock is the consensus of the epoch: the value with the most
        satellites within 5 m of it, refined as their mean (NLOS errors are one-sided, so a
        median would carry them into the clock). What a state must explain is that error.
report  The classifier of one or more replay runs (utrench-replay -o DIR, satellites.csv)
        against those errors: NLOS taken as an error beyond --threshold-m, and against the
        per-satellite labels where they exist; precision and recall of NLOS by geometry
        alone (trench_path), and by each run's probabilities (p_los < 0.5); the real error
        per predicted state; the predicted extra path against the real excess error.
fit     The evidence parameters from one time fold of a run: C/N0 loss of NLOS relative to
        the run's own learned LOS reference (never an absolute level), C/N0 spread, the
        BLOCKED state's mean and spread, the prior floor. Prints those --params names (default
        the BLOCKED state's mean) as replay --set arguments.
score   h50/h95/availability of a run's epochs.csv restricted to one fold.
velocity  The replay's Doppler velocity against the ground truth differenced in time.
cn0     From the true errors alone (no solver run): per elevation band, the C/N0 of LOS
        (|error| <= --los-m) and NLOS (|error| > --threshold-m) signals; the NLOS loss and
        the LOS spread are differences within a band, so no absolute level enters; and the
        real errors of the NLOS signals (what the BLOCKED state must cover).

Folds: "first" and "second" halves of the drive's epochs by time, "all".
Standard library only.
"""
import argparse
import bisect
import csv
import math
import sys

OMEGA_E = 7.2921151467e-5
C_LIGHT = 299792458.0
SYSTEM_LETTER = {1: "G", 4: "R", 8: "E", 32: "C", 16: "J"}


def sat_name(sat_id, system):
    letter = SYSTEM_LETTER.get(system)
    if letter is None:
        return None
    prn = sat_id - 300 if letter == "R" and sat_id > 300 else sat_id
    return "%s%02d" % (letter, prn)


def consensus_clock(values, window_m=5.0):
    best, best_n = None, 0
    for c in values:
        n = sum(1 for v in values if abs(v - c) <= window_m)
        if n > best_n or (n == best_n and best is not None and c < best):
            best, best_n = c, n
    if best is None or best_n < 2:
        return None
    near = [v for v in values if abs(v - best) <= window_m]
    return sum(near) / len(near)


def cmd_errors(a):
    truth = {}
    with open(a.truth) as f:
        for line in f:
            p = line.split()
            if p and p[0] == "point3":
                truth[round(float(p[1]), 2)] = (float(p[2]), float(p[3]), float(p[4]))
    epochs = {}
    with open(a.input) as f:
        for line in f:
            p = line.split()
            if not p or p[0] != "pseudorange3":
                continue
            t = round(float(p[1]), 2)
            name = sat_name(int(p[7]), int(p[8]))
            if name is None:
                continue
            epochs.setdefault(t, []).append(
                (name, float(p[2]), (float(p[4]), float(p[5]), float(p[6])), float(p[9]), float(p[10])))
    rows = 0
    with open(a.output, "w", newline="") as out:
        w = csv.writer(out)
        w.writerow(["tow_s", "sat", "el_deg", "cn0_dbhz", "err_m"])
        for t in sorted(epochs):
            r = truth.get(t)
            if r is None:
                continue
            diffs = {}
            for name, pr, s, el, cn0 in epochs[t]:
                geo = math.dist(s, r) + OMEGA_E * (s[0] * r[1] - s[1] * r[0]) / C_LIGHT
                diffs.setdefault(name[0], []).append((name, pr - geo, el, cn0))
            for sys_letter, items in diffs.items():
                clock = consensus_clock([d for _, d, _, _ in items])
                for name, d, el, cn0 in items:
                    err = "" if clock is None else "%.3f" % (d - clock)
                    w.writerow(["%.2f" % (a.start_tow + t), name, "%.2f" % el, "%.1f" % cn0, err])
                    rows += 1
    print("evidence_fit: %d satellite-epochs written to %s" % (rows, a.output), file=sys.stderr)


def cmd_velocity(a):
    """The replay's Doppler velocity (epochs.csv vel_e/n_mps) against the ground truth
    differenced over about 0.6 s around each epoch, in the local East-North frame."""
    times, points = [], []
    with open(a.truth) as f:
        for line in f:
            p = line.split()
            if p and p[0] == "point3":
                times.append(a.start_tow + float(p[1]))
                points.append((float(p[2]), float(p[3]), float(p[4])))
    dv, dh = [], []
    with open(a.run + "/epochs.csv") as f:
        for r in csv.DictReader(f):
            if r["mode"] != "standard" or not r.get("vel_e_mps"):
                continue
            t = float(r["tow_s"])
            i = bisect.bisect_left(times, t)
            if i < 2 or i + 1 >= len(times):
                continue
            p0, p1, dt = points[i - 2], points[i + 1], times[i + 1] - times[i - 2]
            x, y, z = points[i]
            lon = math.atan2(y, x)
            lat = math.atan2(z, math.hypot(x, y))  # geocentric: a 0.2 deg tilt, 0.3 % of a speed
            d = [(p1[k] - p0[k]) / dt for k in range(3)]
            ve = -math.sin(lon) * d[0] + math.cos(lon) * d[1]
            vn = -math.sin(lat) * math.cos(lon) * d[0] - math.sin(lat) * math.sin(lon) * d[1] + math.cos(lat) * d[2]
            e, n = float(r["vel_e_mps"]), float(r["vel_n_mps"])
            dv.append(math.hypot(e - ve, n - vn))
            if math.hypot(ve, vn) > 3.0:
                h = math.degrees(math.atan2(e, n) - math.atan2(ve, vn))
                dh.append(abs((h + 180.0) % 360.0 - 180.0))
    print("velocity: %d epochs, horizontal error median %.2f m/s, 95th %.2f m/s; heading above 3 m/s: "
          "%d epochs, median %.1f deg, 95th %.1f deg" %
          (len(dv), pct(dv, 0.5), pct(dv, 0.95), len(dh), pct(dh, 0.5), pct(dh, 0.95)))


def read_errors(path):
    errs = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            if r["err_m"]:
                errs[(round(float(r["tow_s"]), 1), r["sat"])] = float(r["err_m"])
    return errs


def read_labels(path):
    labels = {}
    with open(path, encoding="utf-8-sig") as f:
        rd = csv.reader(f, delimiter=";")
        next(rd)
        for p in rd:
            if len(p) < 34 or p[33] not in ("0", "1"):
                continue
            letter = {"GPS": "G", "Glonass": "R", "Galileo": "E", "BeiDou": "C"}.get(p[24])
            if letter:
                labels[(round(float(p[1]), 1), "%s%02d" % (letter, int(p[25])))] = p[33] == "1"
    return labels


def fold_filter(keys_tow, fold):
    tows = sorted(set(keys_tow))
    if fold == "all" or not tows:
        return lambda t: True
    mid = tows[len(tows) // 2]
    return (lambda t: t < mid) if fold == "first" else (lambda t: t >= mid)


def read_sats(run_dir):
    rows = []
    with open(run_dir + "/satellites.csv") as f:
        for r in csv.DictReader(f):
            if r.get("trench_path", "none") == "none" or not r["p_los"]:
                continue
            rows.append(r)
    return rows


def pct(vals, q):
    if not vals:
        return float("nan")
    s = sorted(vals)
    return s[min(len(s) - 1, int(q * len(s)))]


def mad_sigma(vals):
    if len(vals) < 2:
        return float("nan")
    m = pct(vals, 0.5)
    return 1.4826 * pct([abs(v - m) for v in vals], 0.5)


def confusion(pairs):
    """pairs of (predicted_nlos, true_nlos) -> tp fp fn tn precision recall."""
    tp = sum(1 for p, t in pairs if p and t)
    fp = sum(1 for p, t in pairs if p and not t)
    fn = sum(1 for p, t in pairs if not p and t)
    tn = sum(1 for p, t in pairs if not p and not t)
    prec = tp / (tp + fp) if tp + fp else float("nan")
    rec = tp / (tp + fn) if tp + fn else float("nan")
    return tp, fp, fn, tn, prec, rec


def state_of(r):
    probs = [float(r["p_los"]), float(r["p_one"]), float(r["p_two"])]
    pb = r.get("p_blocked") or ""
    probs.append(float(pb) if pb else max(0.0, 1.0 - sum(probs)))
    return ["los", "one", "two", "blocked"][max(range(4), key=lambda k: probs[k])]


def cmd_report(a):
    errs = read_errors(a.errors)
    labels = read_labels(a.labels) if a.labels else {}
    out = sys.stdout
    out.write("NLOS = |real range error| > %.1f m. Rows: classifier; fold %s.\n\n" % (a.threshold_m, a.fold))
    out.write("| classifier | n | TP | FP | FN | TN | precision | recall | labels n | labels precision | labels recall |\n")
    out.write("|---|---|---|---|---|---|---|---|---|---|---|\n")
    first_rows = None
    for spec in a.run:
        name, _, run_dir = spec.partition("=")
        rows = read_sats(run_dir)
        keep = fold_filter([round(float(r["tow_s"]), 1) for r in rows], a.fold)
        rows = [r for r in rows if keep(round(float(r["tow_s"]), 1))]
        if first_rows is None:
            first_rows = (name, rows)
        for label, pred in ((name, lambda r: float(r["p_los"]) < 0.5),) if first_rows[0] != name else (
                ("geometry alone (trench_path)", lambda r: r["trench_path"] != "los"),
                (name, lambda r: float(r["p_los"]) < 0.5)):
            pairs, lpairs = [], []
            for r in rows:
                k = (round(float(r["tow_s"]), 1), r["sat"])
                if k in errs:
                    pairs.append((pred(r), abs(errs[k]) > a.threshold_m))
                if k in labels:
                    lpairs.append((pred(r), labels[k]))
            tp, fp, fn, tn, prec, rec = confusion(pairs)
            _, _, _, _, lprec, lrec = confusion(lpairs)
            out.write("| %s | %d | %d | %d | %d | %d | %.2f | %.2f | %d | %.2f | %.2f |\n" %
                      (label, len(pairs), tp, fp, fn, tn, prec, rec, len(lpairs), lprec, lrec))
    name, rows = first_rows
    out.write("\nReal range error per predicted state (%s, most probable state):\n\n" % name)
    out.write("| state | n | median m | 95th m | share > %.0f m |\n|---|---|---|---|---|\n" % a.threshold_m)
    for st in ("los", "one", "two", "blocked"):
        v = [errs[(round(float(r["tow_s"]), 1), r["sat"])] for r in rows
             if state_of(r) == st and (round(float(r["tow_s"]), 1), r["sat"]) in errs]
        big = sum(1 for x in v if abs(x) > a.threshold_m)
        out.write("| %s | %d | %.1f | %.1f | %.0f %% |\n" %
                  (st, len(v), pct(v, 0.5), pct([abs(x) for x in v], 0.95), 100.0 * big / len(v) if v else float("nan")))
    pred, real = [], []
    for r in rows:
        k = (round(float(r["tow_s"]), 1), r["sat"])
        if k in errs and r["trench_path"] in ("one", "two") and abs(errs[k]) > a.threshold_m and r["extra_path_m"]:
            pred.append(float(r["extra_path_m"]))
            real.append(errs[k])
    if len(pred) > 2:
        mp, mr = sum(pred) / len(pred), sum(real) / len(real)
        cov = sum((p - mp) * (q - mr) for p, q in zip(pred, real))
        sp = math.sqrt(sum((p - mp) ** 2 for p in pred))
        sq = math.sqrt(sum((q - mr) ** 2 for q in real))
        within = sum(1 for p, q in zip(pred, real) if abs(p - q) <= 5.0)
        out.write("\nPredicted extra path (E[Delta]) against the real excess error of reflected-and-NLOS signals: "
                  "n %d, correlation %.2f, within 5 m %.0f %%, median predicted %.1f m, median real %.1f m.\n" %
                  (len(pred), cov / (sp * sq) if sp > 0 and sq > 0 else float("nan"), 100.0 * within / len(pred),
                   pct(pred, 0.5), pct(real, 0.5)))


def cmd_fit(a):
    errs = read_errors(a.errors)
    rows = read_sats(a.run)
    keep = fold_filter([round(float(r["tow_s"]), 1) for r in rows], a.fold)
    los_rel, nlos_rel, blocked_err = [], [], []
    geo_los_nlos = geo_los = geo_nlos_los = geo_nlos = 0
    for r in rows:
        k = (round(float(r["tow_s"]), 1), r["sat"])
        if not keep(k[0]) or k not in errs:
            continue
        e = errs[k]
        nlos = abs(e) > a.threshold_m
        if r["cn0_dbhz"] and r.get("cn0_ref_dbhz"):
            rel = float(r["cn0_dbhz"]) - float(r["cn0_ref_dbhz"])
            (nlos_rel if nlos else los_rel).append(rel)
        if r["trench_path"] == "los":
            geo_los += 1
            geo_los_nlos += nlos
        else:
            geo_nlos += 1
            geo_nlos_los += not nlos
        # What no modelled path explains: NLOS where the trench has no reflection for it.
        if nlos and r["trench_path"] in ("los", "blocked"):
            blocked_err.append(e)
    loss = pct(los_rel, 0.5) - pct(nlos_rel, 0.5)
    sigma = mad_sigma(los_rel)
    b_mean = max(0.0, pct(blocked_err, 0.5))
    b_sigma = 0.5 * (pct(blocked_err, 0.84) - pct(blocked_err, 0.16))
    floor = 0.5 * ((geo_los_nlos / geo_los if geo_los else 0.0) + (geo_nlos_los / geo_nlos if geo_nlos else 0.0))
    floor = min(0.45, max(0.02, floor))
    print("# fold %s: LOS %d and NLOS %d satellite-epochs with C/N0; %d NLOS without a modelled path; "
          "P(NLOS | geometry LOS) %.2f, P(LOS | geometry NLOS) %.2f" %
          (a.fold, len(los_rel), len(nlos_rel), len(blocked_err), geo_los_nlos / max(geo_los, 1),
           geo_nlos_los / max(geo_nlos, 1)), file=sys.stderr)
    fitted = {"cn0_reflection_loss_db": "%.1f" % loss, "cn0_sigma_db": "%.1f" % sigma,
              "blocked_extra_path_mean_m": "%.1f" % b_mean, "blocked_extra_path_sigma_m": "%.1f" % b_sigma,
              "prior_floor": "%.2f" % floor}
    names = list(fitted) if a.params == "all" else [n.strip() for n in a.params.split(",") if n.strip()]
    unknown = [n for n in names if n not in fitted]
    if unknown:
        sys.exit("evidence_fit: --params: unknown %s (known: %s, or all)" % (", ".join(unknown), ", ".join(fitted)))
    print(" ".join("--set %s=%s" % (n, fitted[n]) for n in names))


def cmd_score(a):
    by_mode = {}
    tows = []
    with open(a.run + "/epochs.csv") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        tows.append(round(float(r["tow_s"]), 1))
    keep = fold_filter(tows, a.fold)
    for r in rows:
        if not keep(round(float(r["tow_s"]), 1)):
            continue
        m = by_mode.setdefault(r["mode"], [0, []])
        m[0] += 1
        if r["status"] == "ok" and r["err_h_m"]:
            m[1].append(float(r["err_h_m"]))
    for mode in ("standard", "los-only", "corrected", "probabilistic"):
        if mode in by_mode:
            n, e = by_mode[mode]
            print("%s,%s,%d,%.1f,%.2f,%.2f" % (a.fold, mode, n, 100.0 * len(e) / n, pct(e, 0.5), pct(e, 0.95)))


BANDS_DEG = (0.0, 15.0, 25.0, 35.0, 50.0, 65.0, 90.1)


def cmd_cn0(a):
    rows = []
    with open(a.errors) as f:
        for r in csv.DictReader(f):
            if r["err_m"]:
                rows.append((round(float(r["tow_s"]), 1), float(r["el_deg"]), float(r["cn0_dbhz"]), float(r["err_m"])))
    keep = fold_filter([t for t, _, _, _ in rows], a.fold)
    rows = [r for r in rows if keep(r[0])]
    print("| band deg | LOS n | LOS median dB-Hz | NLOS n | NLOS median dB-Hz | loss dB |")
    print("|---|---|---|---|---|---|")
    losses, weights, resid, nlos_err = [], [], [], []
    for lo, hi in zip(BANDS_DEG, BANDS_DEG[1:]):
        los = [c for _, el, c, e in rows if lo <= el < hi and abs(e) <= a.los_m]
        nlos = [c for _, el, c, e in rows if lo <= el < hi and abs(e) > a.threshold_m]
        ml, mn = pct(los, 0.5), pct(nlos, 0.5)
        resid += [c - ml for c in los]
        if los and nlos:
            losses.append(ml - mn)
            weights.append(min(len(los), len(nlos)))
        print("| %.0f-%.0f | %d | %.1f | %d | %.1f | %.1f |" % (lo, min(hi, 90), len(los), ml, len(nlos), mn, ml - mn))
    nlos_err = [e for _, _, _, e in rows if abs(e) > a.threshold_m]
    loss = sum(l * w for l, w in zip(losses, weights)) / sum(weights) if weights else float("nan")
    print("\nfold %s: NLOS C/N0 loss %.1f dB (band-weighted), LOS C/N0 spread within a band %.1f dB (1.4826 MAD); "
          "NLOS real error median %.1f m, 16-84 %% half-width %.1f m, n %d" %
          (a.fold, loss, mad_sigma(resid), pct(nlos_err, 0.5),
           0.5 * (pct(nlos_err, 0.84) - pct(nlos_err, 0.16)), len(nlos_err)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    e = sub.add_parser("errors")
    e.add_argument("--input", required=True)
    e.add_argument("--truth", required=True)
    e.add_argument("--start-tow", type=float, required=True, help="GPS time of week of t = 0")
    e.add_argument("-o", "--output", required=True)
    r = sub.add_parser("report")
    r.add_argument("--errors", required=True)
    r.add_argument("--run", action="append", required=True, help="NAME=REPLAY_DIR; the first also gives geometry")
    r.add_argument("--labels")
    r.add_argument("--threshold-m", type=float, default=10.0)
    r.add_argument("--fold", choices=("first", "second", "all"), default="all")
    f = sub.add_parser("fit")
    f.add_argument("--errors", required=True)
    f.add_argument("--run", required=True)
    f.add_argument("--threshold-m", type=float, default=10.0)
    f.add_argument("--fold", choices=("first", "second", "all"), default="all")
    f.add_argument("--params", default="blocked_extra_path_mean_m",
                   help="comma list of the parameters to print, or 'all' (default: the BLOCKED state's "
                        "mean, the one the defaults take from real drives; docs/calibration.md says why)")
    v = sub.add_parser("velocity")
    v.add_argument("--run", required=True, help="utrench-replay output folder")
    v.add_argument("--truth", required=True)
    v.add_argument("--start-tow", type=float, required=True, help="GPS time of week of t = 0")
    s = sub.add_parser("score")
    s.add_argument("--run", required=True)
    s.add_argument("--fold", choices=("first", "second", "all"), default="all")
    c = sub.add_parser("cn0")
    c.add_argument("--errors", required=True)
    c.add_argument("--threshold-m", type=float, default=10.0)
    c.add_argument("--los-m", type=float, default=3.0)
    c.add_argument("--fold", choices=("first", "second", "all"), default="all")
    a = ap.parse_args()
    try:
        {"errors": cmd_errors, "report": cmd_report, "fit": cmd_fit, "score": cmd_score, "cn0": cmd_cn0,
         "velocity": cmd_velocity}[a.cmd](a)
    except (OSError, KeyError, ValueError) as ex:
        print("evidence_fit: %s" % ex, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
