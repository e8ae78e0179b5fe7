#!/usr/bin/env python3
"""Test 1 with two detectors side by side: the product default and the paper's rule.

usage: detector_columns.py PRODUCT.json PAPER.json
Reads two `erm-sim experiment --speed 20 --json` files with the responder bo: one run with
`--detector product`, one with `--detector paper`. Prints a Markdown table: GP-UCB's success per
scenario under each detector beside the paper's figure, the averages, and where each detector
first fired (the share of runs first triggered at a 4-20 m bumper gap, the paper's "in time").
"""
import json
import sys


def load(path, detector):
    with open(path) as f:
        campaign = json.load(f)
    if campaign.get("speed_kmh") != 20:
        sys.exit(f"detector_columns.py: {path}: speed_kmh: expected 20 (Test 1), got {campaign.get('speed_kmh')}")
    if campaign.get("detector") != detector:
        sys.exit(f"detector_columns.py: {path}: detector: expected {detector}, got {campaign.get('detector')}")
    if "bo" not in campaign["summary"]:
        sys.exit(f"detector_columns.py: {path}: no responder bo")
    return campaign


def cell(c):
    return f"{c['success_pct']:.0f} ({c['wilson95_lo_pct']:.0f}–{c['wilson95_hi_pct']:.0f})"


def in_time(campaign):
    t = campaign["summary"]["bo"]["first_triggers"]
    runs = sum(t.values())
    return 100.0 * t["4_to_20m"] / runs if runs else 0.0


def main(argv):
    if len(argv) > 1 and argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    product, paper = load(argv[1], "product"), load(argv[2], "paper")
    print("| scenario | GP-UCB, product detector | GP-UCB, paper's detector | paper (BO+GP) |")
    print("|---|---|---|---|")
    for a, b in zip(product["scenarios"], paper["scenarios"]):
        print(f"| {a['id']} | {cell(a['bo'])} | {cell(b['bo'])} | {a['paper']['bo_pct']:g} |")
    paper_avg = sum(s["paper"]["bo_pct"] for s in product["scenarios"]) / len(product["scenarios"])
    print(f"| **average** | **{product['summary']['bo']['success_pct']:.1f}** | **{paper['summary']['bo']['success_pct']:.1f}** "
          f"| **{paper_avg:.1f}** |")
    print(f"| first triggers at 4–20 m | {in_time(product):.0f} % | {in_time(paper):.0f} % | – |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
