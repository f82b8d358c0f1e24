#!/usr/bin/python3
"""Boxplots of the weather features per condition, like figure 5 of Heinzler et al. 2019.

Usage: tools/scripts/plot_features.py DATASET_DIR/dual/frames.csv OUT.png [--split train|test|all]
Reads the frames.csv written by `lidarwx dataset build`; uses complete frames only.
Run with Debian's /usr/bin/python3 (python3-matplotlib).
"""
import argparse
import csv
import collections

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PANELS = [
    ("n_echo1", "N1: echo-1 points in ROI"),
    ("n_echo2", "N2: echo-2 points in ROI"),
    ("mean_r_echo1", "mean r of echo 1 (m)"),
    ("mean_r_echo2", "mean r of echo 2 (m)"),
    ("mean_intensity", "mean intensity"),
    ("var_intensity", "intensity variance"),
    ("eig_x", "eigenvalue x (m$^2$)"),
]


def group_name(row):
    if row["condition"] == "fog":
        return "fog %g m" % float(row["mor_m"])
    if row["condition"] == "rain":
        return "rain %g" % float(row["rain_mm_h"])
    return "clear"


def order_key(name):
    if name == "clear":
        return (0, 0.0)
    kind, value = name.split(" ", 1)
    number = float(value.split()[0])
    return (1, number) if kind == "rain" else (2, -number)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("frames_csv")
    ap.add_argument("out_png")
    ap.add_argument("--split", default="all", choices=["train", "test", "all"])
    args = ap.parse_args()
    groups = collections.defaultdict(lambda: collections.defaultdict(list))
    with open(args.frames_csv, newline="") as f:
        for row in csv.DictReader(f):
            if row["complete"] != "1" or (args.split != "all" and row["split"] != args.split):
                continue
            g = group_name(row)
            for key, _ in PANELS:
                value = row[key]
                valid = (int(row["valid_mask"]) >> list(r[0] for r in PANELS_ALL).index(key)) & 1
                if valid:
                    groups[g][key].append(float(value))
    names = sorted(groups, key=order_key)
    fig, axes = plt.subplots(len(PANELS), 1, figsize=(11, 2.3 * len(PANELS)), sharex=True)
    for ax, (key, title) in zip(axes, PANELS):
        data = [groups[n][key] or [float("nan")] for n in names]
        ax.boxplot(data, showfliers=False, widths=0.6)
        ax.set_ylabel(title, fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    axes[-1].set_xticks(range(1, len(names) + 1))
    axes[-1].set_xticklabels(names, rotation=30, ha="right", fontsize=8)
    fig.suptitle("lidarwx simulated features per condition (complete frames, ROI x 0-20 m, |y| <= 1.5 m)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out_png, dpi=80)
    counts = ", ".join("%s: %d" % (n, len(groups[n]["n_echo1"])) for n in names)
    print("frames per condition: " + counts)


# Column order of the paper's 16 features (bits 0..15 of valid_mask); the isolated-return
# counts that follow are not plotted.
PANELS_ALL = [(n, "") for n in [
    "n_echo1", "n_echo2", "n_echo3", "mean_r_echo1", "mean_r_echo2", "mean_r_echo3",
    "mean_echo", "var_echo", "mean_r", "mean_phi", "mean_theta", "var_intensity",
    "mean_intensity", "eig_x", "eig_y", "eig_z"]]

if __name__ == "__main__":
    main()
