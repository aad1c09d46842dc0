"""Tabulates what the robot base costs each controller, from the per-episode rows that
regenerate.sh writes ({base}_episodes.csv.gz, the paper's sweep: N = 11..21, 100 episodes each;
ORCA and SFM on layout seeds 9, 10, 42, 123, 456, a learned agent's 5 training seeds each on its
own layout seed). Per (controller, base): safe success (goal reached without a collision, % of
episodes), collisions per episode, freezing (% of steps), path length and time to goal (mean over
the episodes that reached the goal), jerk is in {base}_per_seed.csv. Each value is the mean over
the five seeds ± their standard deviation. Then the scenario files and the UCY replays
({files,replays}_{base}_per_seed.csv: a learned agent's seeds are <name>_s<seed>, each on every
layout seed, and its cell is over the training seeds). Writes table.md and safe_success.svg next
to the inputs.
Usage: python3 assets/results/nonholonomic/summarise.py assets/results/nonholonomic
       python3 assets/results/nonholonomic/summarise.py --compact OUT.csv.gz EPISODES.csv...
"""
import csv
import gzip
import re
import statistics
import sys
from collections import defaultdict
from pathlib import Path

BASES = ["holonomic", "unicycle", "diff_drive"]
# the columns of `throng eval`'s episodes.csv the table reads
COLUMNS = ["agent", "density", "seed", "episode", "outcome", "steps", "collisions",
           "freezing_steps", "path_length", "time_to_goal"]
AGENTS = ["ORCA", "SFM", "PSS_Social", "PSS_Social_unicycle"]


def episodes(path):
    with gzip.open(path, "rt", newline="") as f:
        return list(csv.DictReader(f))


def per_seed(rows, value, keep=lambda r: True):
    by_seed = defaultdict(list)
    for r in rows:
        if keep(r):
            by_seed[r["seed"]].append(value(r))
    return [statistics.mean(v) for _, v in sorted(by_seed.items()) if v]


def cell(xs, dec):
    if not xs:
        return "—"
    sd = statistics.stdev(xs) if len(xs) > 1 else 0.0
    return f"{statistics.mean(xs):.{dec}f} ± {sd:.{dec}f}"


def jerk(d, base, agent):
    p = d / f"{base}_per_seed.csv"
    with open(p, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["agent"] == agent]
    by_seed = defaultdict(list)
    for r in rows:
        by_seed[r["seed"]].append(float(r["avg_jerk"]))
    return [statistics.mean(v) for _, v in sorted(by_seed.items())]


def main(folder):
    d = Path(folder)
    refused = {}
    if (d / "refused.txt").exists():
        for line in (d / "refused.txt").read_text().splitlines():
            base, _, msg = line.partition(": ")
            refused[base] = msg
    table, safe = [], {}
    for base in BASES:
        rows = episodes(d / f"{base}_episodes.csv.gz")
        for agent in AGENTS:
            mine = [r for r in rows if r["agent"] == agent]
            if not mine:
                continue
            ss = per_seed(mine, lambda r: 100.0 * (r["outcome"] == "safe_success"))
            safe[(agent, base)] = ss
            table.append([
                agent, base, cell(ss, 1),
                cell(per_seed(mine, lambda r: float(r["collisions"])), 2),
                cell(per_seed(mine, lambda r: 100.0 * int(r["freezing_steps"]) / int(r["steps"])), 2),
                cell(per_seed(mine, lambda r: float(r["path_length"]),
                              lambda r: r["time_to_goal"] != ""), 2),
                cell(per_seed(mine, lambda r: float(r["time_to_goal"]),
                              lambda r: r["time_to_goal"] != ""), 2),
                cell(jerk(d, base, agent), 3),
            ])
    out = ["# What the robot base costs each controller", "",
           "The paper's sweep (random scenario, N = 11–21, 100 episodes each) per base at the "
           "default limits of docs/kinematics.md: ORCA and SFM on layout seeds 9, 10, 42, 123, "
           "456, each learned agent by the paper's protocol (its 5 shipped training seeds, each "
           "on its own layout seed); mean ± sd over the five seeds. Safe success: goal reached with no collision (% of episodes); "
           "freezing: % of steps; path length (m) and time to goal (s): episodes that reached "
           "the goal (a base turning on the spot is below the 0.05 m/s freezing speed, so it counts as "
           "frozen). Regenerate: `bash assets/results/nonholonomic/regenerate.sh`.", "",
           "| controller | base | safe success % | collisions / episode | freezing % | "
           "path length m | time to goal s | jerk |",
           "|---|---|---|---|---|---|---|---|"]
    out += ["| " + " | ".join(r) + " |" for r in table]
    if refused:
        out += ["", "The shipped (holonomic) PSS_Social cannot drive a base; `throng eval` "
                "refuses it with one line:", ""]
        out += [f"- {b}: `{m}`" for b, m in refused.items()]
    out += ["", "![safe success by base](safe_success.svg)", ""]
    out += freezing_table(d)
    out += files_table(d, "files", "## Scenario files", [
        "The shipped scenario files (`assets/scenarios/*.toml`, each at its own crowd, layout "
        "seeds 9, 10, 42, 123, 456, 100 episodes each): safe success %, mean ± sd over the "
        "layout seeds (ORCA, SFM) or over the 5 training seeds, each the mean over the layout "
        "seeds (learned agents). A base is not pushed by the obstacles' soft force either: "
        "driving into a wall is an obstacle collision, which ends safe success."])
    out += files_table(d, "replays", "## Recorded crowds", [
        "The six UCY replay scenes (`assets/scenarios/real_crowds/*.toml`: recorded pedestrians, "
        "non-reactive, scale 0.5; layout seeds 9, 10, 42, 123, 456, 20 episodes each): safe "
        "success %, the same statistic as for the scenario files."])
    (d / "table.md").write_text("\n".join(out))
    write_svg(d / "safe_success.svg", safe)


def freezing_table(d):
    """What the freezing metric counts on a base, from freezing_{base}.csv (examples/base_freezing.rs):
    frozen steps as % of all steps, and the shares of them turning in place (|ω| ≥ 0.5 rad/s) and
    standing; a learned agent's cells are mean ± sd over its training seeds (<name>_s<seed>)."""
    out = ["## What freezing counts on a base", "",
           "On the paper's sweep as above: the frozen steps (speed < 0.05 m/s, goal not reached) "
           "as % of all steps, pooled over the episodes (the table above averages each "
           "episode's share, so its numbers are lower), and how many of them turn in place "
           "(|ω| ≥ 0.5 rad/s) or stand still (`examples/base_freezing.rs`; its frozen steps "
           "equal `throng eval`'s). ORCA and SFM: one pool over the 5 layout seeds; a learned "
           "agent: mean ± sd over its 5 training seeds.", "",
           "| controller | base | frozen % of steps | of them turning in place % | standing % |",
           "|---|---|---|---|---|"]
    rows = 0
    for base in BASES:
        p = d / f"freezing_{base}.csv"
        if not p.exists():
            continue
        by = defaultdict(list)
        with open(p, newline="") as f:
            for r in csv.DictReader(f):
                m = re.fullmatch(r"(.+)_s(\d+)", r["agent"])
                steps, frozen, turning = (int(r[k]) for k in ("steps", "frozen_steps", "frozen_turning"))
                by[m[1] if m else r["agent"]].append(
                    (100.0 * frozen / steps, 100.0 * turning / max(frozen, 1),
                     100.0 * (frozen - turning) / max(frozen, 1)))
        for agent, vs in by.items():
            cols = [[v[i] for v in vs] for i in range(3)]
            out.append(f"| {agent} | {base} | " + " | ".join(
                cell(c, 1) if len(c) > 1 else f"{c[0]:.1f}" for c in cols) + " |")
            rows += 1
    return out + [""] if rows else []


def files_table(d, prefix, title, text):
    """Safe success % per scenario, controller and base from {prefix}_{base}_per_seed.csv: mean
    ± sd over the layout seeds, or, for a learned agent's training seeds (<name>_s<seed>), over
    the training seeds of each one's mean over the layout seeds."""
    by = defaultdict(list)
    for base in BASES:
        p = d / f"{prefix}_{base}_per_seed.csv"
        if not p.exists():
            return []
        runs = defaultdict(list)
        with open(p, newline="") as f:
            for r in csv.DictReader(f):
                m = re.fullmatch(r"(.+)_s(\d+)", r["agent"])
                v = 100.0 * float(r["safe_success_rate"])
                if m:
                    runs[(r["scenario"], m[1], m[2])].append(v)
                else:
                    by[(r["scenario"], r["agent"], base)].append(v)
        for (scenario, agent, _), vs in sorted(runs.items()):
            by[(scenario, agent, base)].append(statistics.mean(vs))
    out = [title, "", *text, "",
           "| scenario | controller | holonomic | unicycle | diff_drive |", "|---|---|---|---|---|"]
    for scenario, agent in sorted({(s, a) for s, a, _ in by}):
        out.append(f"| {scenario} | {agent} | " + " | ".join(
            cell(by[(scenario, agent, b)], 1) if by.get((scenario, agent, b)) else "refused"
            for b in BASES) + " |")
    return out + [""]


def write_svg(path, safe):
    """A grouped bar chart: safe success % per controller, one bar per base (± sd)."""
    agents = [a for a in AGENTS if any((a, b) in safe for b in BASES)]
    colors = {"holonomic": "#4c78a8", "unicycle": "#f58518", "diff_drive": "#54a24b"}
    w, h, left, bottom, top = 640, 360, 60, 50, 30
    group = (w - left - 20) / max(len(agents), 1)
    bar = group / (len(BASES) + 1)
    y = lambda v: top + (h - top - bottom) * (1 - v / 100.0)
    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
         f'font-family="sans-serif" font-size="12">',
         f'<rect width="{w}" height="{h}" fill="white"/>',
         f'<text x="{w / 2}" y="18" text-anchor="middle">Safe success % by robot base '
         f'(paper sweep, mean ± sd over 5 layout seeds)</text>']
    for v in range(0, 101, 20):
        s.append(f'<line x1="{left}" x2="{w - 20}" y1="{y(v)}" y2="{y(v)}" stroke="#ddd"/>')
        s.append(f'<text x="{left - 6}" y="{y(v) + 4}" text-anchor="end">{v}</text>')
    for i, a in enumerate(agents):
        x0 = left + i * group + bar / 2
        for j, b in enumerate(BASES):
            xs = safe.get((a, b))
            x = x0 + j * bar
            if not xs:
                s.append(f'<text x="{x + bar / 2}" y="{y(0) - 4}" text-anchor="middle" '
                         f'font-size="10">n/a</text>')
                continue
            m = statistics.mean(xs)
            sd = statistics.stdev(xs) if len(xs) > 1 else 0.0
            s.append(f'<rect x="{x:.1f}" y="{y(m):.1f}" width="{bar * 0.9:.1f}" '
                     f'height="{y(0) - y(m):.1f}" fill="{colors[b]}"/>')
            cx = x + bar * 0.45
            s.append(f'<line x1="{cx:.1f}" x2="{cx:.1f}" y1="{y(min(m + sd, 100)):.1f}" '
                     f'y2="{y(max(m - sd, 0)):.1f}" stroke="black"/>')
        s.append(f'<text x="{x0 + 1.5 * bar:.1f}" y="{h - bottom + 18}" '
                 f'text-anchor="middle">{a}</text>')
    for j, b in enumerate(BASES):
        s.append(f'<rect x="{left + j * 120}" y="{h - 18}" width="12" height="12" '
                 f'fill="{colors[b]}"/><text x="{left + j * 120 + 16}" y="{h - 8}">{b}</text>')
    s.append("</svg>")
    path.write_text("\n".join(s) + "\n")


def compact(dst, srcs):
    import io
    text = io.StringIO(newline="")
    w = csv.DictWriter(text, COLUMNS, extrasaction="ignore")
    w.writeheader()
    for src in srcs:
        with open(src, newline="") as f:
            w.writerows(csv.DictReader(f))
    # mtime 0: the same rows give the same bytes
    with open(dst, "wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", mtime=0, filename="") as z:
        z.write(text.getvalue().encode())


if __name__ == "__main__":
    if sys.argv[1] == "--compact":
        compact(sys.argv[2], sys.argv[3:])
    else:
        main(sys.argv[1])
