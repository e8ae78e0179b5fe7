#!/usr/bin/env python3
"""Table 1 of a campaign report: both tests side by side, beside the paper's numbers.

usage: table1.py TEST1.json TEST2.json [RESPONDER ...] [--product TEST1_PRODUCT.json]
Reads two `erm-sim experiment --json` files (Test 1 at 20 km/h, Test 2 at 30 km/h) and prints two
Markdown tables: the paper's layout (per scenario, BO+GP and random in both tests, each beside
the paper's number; only when both files have bo and random), then every responder's average
over the nine scenarios in both tests. The
responders of the second table default to every responder of the Test 1 file. Cells: success %,
with the Wilson 95 % interval in the first table.
With --product, TEST1.json is the paper's detector (the reproduction) and TEST1_PRODUCT.json the
same Test 1 with the product's detector: its BO+GP column stands beside the paper's, and the
averages gain a column.
"""
import json
import sys


def load(path, kmh):
    with open(path) as f:
        campaign = json.load(f)
    if campaign.get("speed_kmh") != kmh:
        sys.exit(f"table1.py: {path}: speed_kmh: expected {kmh}, got {campaign.get('speed_kmh')}")
    return campaign


def cell(c):
    return f"{c['success_pct']:.0f} ({c['wilson95_lo_pct']:.0f}–{c['wilson95_hi_pct']:.0f})"


def paper_average(campaign, key):
    return sum(s["paper"][key] for s in campaign["scenarios"]) / len(campaign["scenarios"])


def main(argv):
    if len(argv) > 1 and argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    if len(argv) < 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    argv = list(argv)
    product = None
    if "--product" in argv:
        i = argv.index("--product")
        if i + 1 >= len(argv):
            sys.exit("table1.py: --product: expected a file")
        product = load(argv[i + 1], 20)
        del argv[i:i + 2]
    tests = [load(argv[1], 20), load(argv[2], 30)]
    responders = argv[3:] or list(tests[0]["summary"].keys())
    for t, path in zip(tests, argv[1:3]):
        missing = [r for r in responders if r not in t["summary"]]
        if missing:
            sys.exit(f"table1.py: {path}: no responder {', '.join(missing)}")
    if product is not None:
        missing = [r for r in responders if r not in product["summary"]]
        if missing:
            sys.exit(f"table1.py: --product: no responder {', '.join(missing)}")
    if all("bo" in t["summary"] and "random" in t["summary"] for t in tests):
        paper_layout(tests, product)
        print()
    averages(tests, responders, product)
    return 0


def paper_layout(tests, product):
    extra = " Test 1 BO+GP, product detector |" if product else ""
    first = "Test 1 BO+GP, paper's detector" if product else "Test 1 BO+GP"
    print(f"| scenario | {first} | paper |{extra} Test 1 random | paper | Test 2 BO+GP | paper | Test 2 random | paper |")
    print("|---|---|---|" + ("---|" if product else "") + "---|---|---|---|---|---|")
    for i, sid in enumerate(s["id"] for s in tests[0]["scenarios"]):
        row = [str(sid)]
        for k, t in enumerate(tests):
            s = t["scenarios"][i]
            row += [cell(s["bo"]), f"{s['paper']['bo_pct']:g}"]
            if k == 0 and product:
                row += [cell(product["scenarios"][i]["bo"])]
            row += [cell(s["random"]), f"{s['paper']['random_pct']:g}"]
        print("| " + " | ".join(row) + " |")
    row = ["**average**"]
    for k, t in enumerate(tests):
        row += [f"**{t['summary']['bo']['success_pct']:.1f}**", f"**{paper_average(t, 'bo_pct'):.1f}**"]
        if k == 0 and product:
            row += [f"**{product['summary']['bo']['success_pct']:.1f}**"]
        row += [f"**{t['summary']['random']['success_pct']:.1f}**", f"**{paper_average(t, 'random_pct'):.1f}**"]
    print("| " + " | ".join(row) + " |")


def averages(tests, responders, product):
    extra = " Test 1, product detector |" if product else ""
    first = "Test 1 (20 km/h, paper's detector)" if product else "Test 1 (20 km/h, detector)"
    print(f"| responder | {first} |{extra} Test 2 (30 km/h, manual at 12 m) | paper, Test 1 / Test 2 |")
    print("|---|---|---|---|" + ("---|" if product else ""))
    paper = {"bo": (paper_average(tests[0], "bo_pct"), paper_average(tests[1], "bo_pct")),
             "random": (paper_average(tests[0], "random_pct"), paper_average(tests[1], "random_pct")),
             "none": (0.0, 0.0)}
    for r in responders:
        p = f"{paper[r][0]:.1f} / {paper[r][1]:.1f}" if r in paper else "–"
        extra = f" {product['summary'][r]['success_pct']:.1f} |" if product else ""
        print(f"| {r} | {tests[0]['summary'][r]['success_pct']:.1f} |{extra} {tests[1]['summary'][r]['success_pct']:.1f} | {p} |")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
