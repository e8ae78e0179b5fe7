#!/usr/bin/env python3
"""The detector report's body (docs/report/detector.md), from the study and the closed loops.

usage: detector_report.py STUDY.json PRODUCT.json PAPER.json FALSE_ALARMS.json
  STUDY.json         erm-sim detector-study's detector_study.json
  PRODUCT.json       erm-sim experiment --speed 20 --detector product --json (bo, random, none)
  PAPER.json         the same with --detector paper
  FALSE_ALARMS.json  erm-sim experiment --false-alarms --detector product --json (the closed
                     loop's own count, beside the replayed one)
Prints Markdown: the answer (both detectors against the targets), every candidate at the
product rate, the ROC's points, the lamp posts' check.
"""
import json
import sys


def load(path):
    with open(path) as f:
        return json.load(f)


def rate(fa):
    return f"{fa['per_hour']:.1f} ({fa['per_hour_lo']:.1f}–{fa['per_hour_hi']:.1f})"


def bands(t):
    n = t["drives"]
    pct = lambda k: 100.0 * t[k] / n if n else 0.0
    return f"{pct('in_time'):.1f} % ({t['in_time']} of {n}); ≥ 20 m {t['far']}, < 4 m {t['late']}, never {t['never']}"


def in_time_pct(campaign):
    t = campaign["summary"]["bo"]["first_triggers"]
    runs = sum(t.values())
    return 100.0 * t["4_to_20m"] / runs if runs else 0.0


def point(candidate, rate_per_hour):
    return next(p for p in candidate["roc"] if p["target_per_hour"] == rate_per_hour)


def main(argv):
    if len(argv) > 1 and argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    if len(argv) != 5:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    study, product, paper, nominal = (load(p) for p in argv[1:5])
    for c, d in ((product, "product"), (paper, "paper"), (nominal, "product")):
        if c.get("detector") != d:
            sys.exit(f"detector_report.py: a campaign of detector {c.get('detector')}, expected {d}")
    rate_h = study["product_rate_per_hour"]
    by_name = {c["name"]: c for c in study["candidates"]}
    chosen = study["product_default"]
    prod = point(by_name[chosen], rate_h)
    paper_point = by_name["paper"]["paper_points"][0]
    drives = study["drives"]
    ev = drives["evaluation"]
    closed_loop_fa = next(f for f in nominal["false_alarms"] if f["approach"] == "all")
    bo = lambda c: c["summary"]["bo"]["success_pct"]

    print("## The answer")
    print()
    print("![ROC](images/detector_roc.png)")
    print()
    print(f"| Test 1 and nominal driving | product default ({chosen}) | the paper's rule (the reproduction) | target |")
    print("|---|---|---|---|")
    print(f"| false alarms per hour of nominal driving (95 % interval; {ev['drives']} drives, {ev['hours']:.1f} h) "
          f"| **{rate(prod['false_alarms'])}** | {rate(paper_point['false_alarms'])} | ≤ 1 |")
    print(f"| nominal drives that fire at all | {100.0 * prod['false_alarms']['drives_fired'] / ev['drives']:.1f} % "
          f"| {100.0 * paper_point['false_alarms']['drives_fired'] / ev['drives']:.1f} % | – |")
    print(f"| Test 1's first triggers at a 4–20 m bumper gap | **{in_time_pct(product):.1f} %** | {in_time_pct(paper):.1f} % | ≥ 80 % |")
    print(f"| Test 1 GP-UCB success | **{bo(product):.1f} %** | {bo(paper):.1f} % | ≥ 71.1 % (the paper's) |")
    print(f"| Test 1 random / no action | {product['summary']['random']['success_pct']:.1f} / {product['summary']['none']['success_pct']:.1f} % "
          f"| {paper['summary']['random']['success_pct']:.1f} / {paper['summary']['none']['success_pct']:.1f} % | paper 23.9 / 0 % |")
    print()
    print("**What differs:** the product watches e_t over the drivable corridor ahead (the lane-wide band of road the car's "
          "path will cover, 40 m deep, which a kerbside lamp post never enters) and fires when 3 errors in a row exceed a ULe "
          f"calibrated on nominal drives to {rate_h:g} false alarms an hour; the paper extrapolates the whole frame's e_t "
          "and sets ULe at its 99.5 % quantile, which the lamp posts' spikes cross a few hundred times an hour.")
    print()
    print(f"The closed loop counts the same: `erm-sim experiment --false-alarms --detector product` "
          f"({closed_loop_fa['drives']} drives, {closed_loop_fa['hours']:.2f} h, another seed) gives "
          f"{closed_loop_fa['per_hour']:.1f} false alarms an hour ({closed_loop_fa['responses']} responses).")
    print()
    print("## Test 1 per scenario")
    print()
    print("| scenario | GP-UCB, product detector | GP-UCB, paper's detector | paper (BO+GP) | product: first trigger, median bumper gap |")
    print("|---|---|---|---|---|")
    weak = []
    for a, b in zip(product["scenarios"], paper["scenarios"]):
        runs = [r for r in product["runs"] if r["responder"] == "bo" and r["scenario"] == a["id"]]
        gaps = sorted(r["trigger_bumper_gap_m"] for r in runs if r["triggered"])
        gap = gaps[len(gaps) // 2] if gaps else float("nan")
        print(f"| {a['id']} | {a['bo']['success_pct']:.0f} | {b['bo']['success_pct']:.0f} | {a['paper']['bo_pct']:g} | {gap:.1f} m |")
        if a["bo"]["success_pct"] + 30 <= b["bo"]["success_pct"]:
            ends = {}
            for r in runs:
                ends[r["end"]] = ends.get(r["end"], 0) + 1
            after = sorted((r["ticks"] - r["trigger_tick"]) * 0.05 for r in runs if r["end"] == "collision" and r["triggered"])
            weak.append(f"scenario {a['id']}: {a['bo']['success_pct']:.0f} % against {b['bo']['success_pct']:.0f} %, "
                        f"first triggered at a median {gap:.1f} m; ends {', '.join(f'{k} {v}' for k, v in sorted(ends.items()))}"
                        + (f"; the collisions come a median {after[len(after) // 2]:.1f} s after the first trigger" if after else ""))
    print()
    if weak:
        print("Where the product does worse than the paper's rule: " + "; ".join(weak) + ".")
        print()
    print("## Every candidate, calibrated the same way")
    print()
    print(f"Each calibrated to {rate_h:g} false alarms an hour on the calibration drives only (seed "
          f"{drives['calibration']['seed']}, {drives['calibration']['drives']} drives, {drives['calibration']['hours']:.1f} h), "
          f"measured on drives the calibration never saw: nominal (seed {ev['seed']}) and obstacle drives "
          f"(the selection set, seed {drives['selection']['seed']}, {drives['selection']['drives']} drives, which chooses the "
          f"default; Test 1's own, seed {drives['test1']['seed']}, reported only).")
    print()
    print("| candidate | what it adds | false alarms per hour | selection: first trigger at 4–20 m | Test 1: at 4–20 m |")
    print("|---|---|---|---|---|")
    for c in study["candidates"]:
        p = point(c, rate_h)
        name = f"**{c['name']}**" if c["name"] == chosen else c["name"]
        print(f"| {name} | {c['help']} | {rate(p['false_alarms'])} | {bands(p['selection'])} | "
              f"{100.0 * p['test1']['in_time'] / max(1, p['test1']['drives']):.1f} % |")
    p = paper_point
    print(f"| paper, the file's ULe | Burr III, ρ = 0.995 (METHOD.md §4) | {rate(p['false_alarms'])} | {bands(p['selection'])} | "
          f"{100.0 * p['test1']['in_time'] / max(1, p['test1']['drives']):.1f} % |")
    print()
    print("The rule that chose the default, stated before the final run: among the candidates calibrated to "
          f"{rate_h:g} an hour whose evaluation rate is at most 1 an hour, the most selection drives first triggered at "
          "4–20 m; ties go to the earlier (simpler) candidate. A candidate with the nominal baseline needs the car's place "
          "on its route, which the supervisor does not have: a study only.")
    print()
    if "posts" in study:
        q = study["posts"]
        print("## The lamp posts and the paper's rule (reproduced)")
        print()
        print(f"Nominal drives that fire under the paper's rule ({q['drives']} drives each): with the lamp posts "
              f"{q['with_posts_pct']:.1f} %; with the posts left out of the frames but the with-post ULe "
              f"{q['without_posts_same_ule_pct']:.1f} %; with the posts left out and ULe re-fitted without them by the paper's "
              f"own recipe {q['without_posts_refit_pct']:.1f} %. The campaign report's earlier \"5.1 % without posts\" was the "
              "second figure: the thresholds fitted with the posts are higher. The posts are not why the paper's rule fires; "
              "its quantile threshold is.")
        print()
    print("## The ROC's points")
    print()
    over = [(c["name"], point(c, rate_h)["false_alarms"]) for c in study["candidates"]
            if point(c, rate_h)["false_alarms"]["per_hour_lo"] > rate_h]
    print("Per candidate and calibration rate: the measured false alarms per hour and the selection drives first "
          "triggered at 4–20 m (the figure above). How well the Gumbel fit of a few hundred drive maxima per location "
          f"predicts the rate: at {rate_h:g} an hour, {len(study['candidates']) - len(over)} of {len(study['candidates'])} "
          "candidates measure at or below the target within their interval"
          + ("; above it: " + ", ".join(f"{n} ({f['per_hour']:.1f} an hour, and {by_name[n]['calibration_check']['per_hour']:.1f} "
                                          f"on the calibration drives themselves)" for n, f in over)
             + (": for them the Gumbel fit misses the rate even on the drives it was fitted to (its tail is too light "
                "for their maxima)" if all(by_name[n]["calibration_check"]["per_hour"] > rate_h for n, _ in over)
                else ": for them the Gumbel tail does not carry over to other drives")
             + ", and a rate calibrated so is not one to rely on" if over else "")
          + ".")
    print()
    rates = [p["target_per_hour"] for p in study["candidates"][0]["roc"]]
    print("| candidate | " + " | ".join(f"{r:g}/h" for r in rates) + " |")
    print("|---|" + "---|" * len(rates))
    for c in study["candidates"]:
        cells = [f"{p['false_alarms']['per_hour']:.1f}: {100.0 * p['selection']['in_time'] / max(1, p['selection']['drives']):.0f} %"
                 for p in c["roc"]]
        print(f"| {c['name']} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
