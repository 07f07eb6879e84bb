#!/usr/bin/env python3
"""Every flag of every fvg app, from the apps themselves, and one vocabulary across them.

Runs each `fvg-<stage> --dump-flags` (a hidden flag of the shared app shell, libs/app: every
option's names, help text, default and value type as JSON) and

  --write FILE   writes the table (docs/cli.md);
  --check FILE   fails when FILE differs from what --write would write, or when two apps
                 disagree on a shared option (below).

A shared option is one long name used by several apps. It must mean the same in all of them:
the same kind (flag or value), the same value type and allowed values, the same default, and
for the options the shell defines once (libs/app: AddOutsideImageOption, ...) the same help
text. A concept also has one name only: the synonyms below are refused.

  scripts/cli_table.py --bin build/bin --write docs/cli.md
"""
import argparse
import json
import pathlib
import re
import subprocess
import sys

APPS = ["fvg-render", "fvg-import", "fvg-silhouettes", "fvg-refine-poses", "fvg-reconstruct", "fvg-plan",
        "fvg-run", "fvg-eval"]

# One name per concept: a synonym on the left is an error naming the flag to use.
SYNONYMS = {
    "threshold-mode": "--threshold (the mode) and --threshold-value (the grey level)",
    "focal": "--fx", "focal-length": "--fx", "f": "--fx",
    "hull-threads": "--threads", "num-threads": "--threads", "jobs": "--threads",
    "no-progress": "--quiet", "silent": "--quiet",
    "centre": "--center (a point x,y,z) or --center-method",
    "center-choice": "--center-method", "centering": "--center-method",
    "outside": "--outside-image", "output": "--out", "output-dir": "--out", "out-dir": "--out",
    "data": "--dataset", "dataset-dir": "--dataset", "input-dataset": "--dataset",
    "points": None,  # fvg-refine-poses --points (write points.ply) is a flag of its own
    "n-points": "--ns", "sphere-points": "--ns",
    "methods": None,  # fvg-eval --methods is a list of --method values
}

# Help text defined once in libs/app: the same words in every app (which may add a note).
SAME_HELP = {"outside-image", "center-method", "suspect-views", "threshold", "threshold-value", "quiet", "config",
             "help", "version"}
# Help text that starts the same (the app adds what the option acts on).
SAME_HELP_PREFIX = {"threads": "Worker threads (0 = all cores)", "method": "Reconstruction method:"}

# Shared options whose default depends on the input in one app; the reason is printed in docs/cli.md.
DEFAULT_DEPENDS_ON_INPUT = {
    ("fvg-run", "threshold"): "fixed for the rendered scene of --object (its known background), auto for --dataset",
}


def dump(bin_dir, app):
    exe = pathlib.Path(bin_dir) / app
    if not exe.exists():
        raise SystemExit(f"cli_table.py: error: {exe}: no such app (build it first)")
    run = subprocess.run([str(exe), "--dump-flags"], capture_output=True, text=True, timeout=60)
    if run.returncode != 0:
        raise SystemExit(f"cli_table.py: error: {exe} --dump-flags exited {run.returncode}: {run.stderr.strip()}")
    return json.loads(run.stdout)


def allowed_values(type_name):
    match = re.search(r"\{([^}]*)\}", type_name)
    return set(v.strip() for v in match.group(1).split(",")) if match else None


def check(apps):
    problems = []
    by_name = {}
    for app in apps:
        for option in app["options"]:
            for name in option["long_names"]:
                if name in SYNONYMS and SYNONYMS[name]:
                    problems.append(f"{app['app']} --{name}: use {SYNONYMS[name]}, the name every app uses")
                by_name.setdefault(name, []).append((app["app"], option))
    for name, uses in sorted(by_name.items()):
        if len(uses) < 2:
            continue
        first_app, first = uses[0]
        for app, option in uses[1:]:
            where = f"--{name}: {first_app} and {app}"
            if (first["type"] == "FLAG") != (option["type"] == "FLAG"):
                problems.append(f"{where} disagree on flag or value ({first['type']} vs {option['type']})")
                continue
            a, b = allowed_values(first["type"]), allowed_values(option["type"])
            if a is not None and b is not None:
                # An app may accept fewer values (fvg-run has the sphere methods only) but no other ones.
                if not (a <= b or b <= a):
                    problems.append(f"{where} allow different values ({sorted(a)} vs {sorted(b)})")
            elif first["type"] != option["type"]:
                problems.append(f"{where} disagree on the value type ({first['type']} vs {option['type']})")
            if first["default"] != option["default"] and (app, name) not in DEFAULT_DEPENDS_ON_INPUT and (
                    first_app, name) not in DEFAULT_DEPENDS_ON_INPUT:
                problems.append(f"{where} disagree on the default ({first['default']!r} vs {option['default']!r})")
            # The same words; an app may add a note (fvg-run: a default that depends on the input).
            x, y = sorted((first["description"], option["description"]), key=len)
            if name in SAME_HELP and not y.startswith(x):
                problems.append(f"{where} describe it differently: {first['description']!r} vs {option['description']!r}")
        if name in SAME_HELP_PREFIX:
            for app, option in uses:
                if not option["description"].startswith(SAME_HELP_PREFIX[name]):
                    problems.append(f"{app} --{name}: help must start with {SAME_HELP_PREFIX[name]!r}")
    return problems, by_name


def cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def table(apps, by_name):
    lines = ["# Command lines", "",
             "<!-- Generated by scripts/cli_table.py from the apps' --dump-flags; do not edit by hand. -->", "",
             "Every app takes the options below. The same name means the same thing with the same default in",
             "every app that has it (the test `cli.table` checks it). Every app also reads `--config FILE`",
             "(TOML or INI: `name = value` lines, names without the dashes) and writes `config.toml` beside",
             "`summary.json` in `--out`: the options the run was given, and the others as comments with",
             "their defaults.",
             "`fvg-x --config OUT/config.toml --out OTHER` repeats the run (options on the command line",
             "override the file). A bad value exits 2 and names the allowed ones.", "",
             "Work that can take more than a second reports progress on stderr (`fvg::Progress`), at most",
             "four lines a second: `[task] done/total unit, elapsed, rate unit/s, eta T[: detail]`, e.g.",
             "`[exact hull: viewing edges] 24/49 views, 12.0 s, 2.00 views/s, eta 12.5 s`. The eta is the",
             "rate so far applied to what is left; `eta <=` when the total is a limit (solver iterations,",
             "compression centres); no total, no eta (the hull's traced edges). Steps that are often quick",
             "(the exact hull, voxel carving, the visual hull's per-view tables, the silhouette consistency",
             "check, reading masks) print nothing when they end within a second. `-q` silences it.", "",
             "## Shared options", "", "| Option | Apps | Default |", "|---|---|---|"]
    for name, uses in sorted(by_name.items()):
        if len(uses) < 2 or name in ("help", "version"):
            continue
        defaults = sorted({o["default"] for _, o in uses})
        lines.append(f"| `--{name}` | {', '.join(a for a, _ in uses)} | {cell(', '.join(d or '-' for d in defaults))} |")
    lines.append("")
    for (app, name), why in sorted(DEFAULT_DEPENDS_ON_INPUT.items()):
        lines.append(f"- {app} `--{name}`: the default depends on the input: {why}.")
    for app in apps:
        lines += ["", f"## {app['app']}", "", cell(app["description"]), "",
                  "| Option | Value | Default | Meaning |", "|---|---|---|---|"]
        for option in app["options"]:
            names = ", ".join(f"`{n}`" for n in option["name"].split(","))
            value = "" if option["type"] == "FLAG" else cell(option["type"])
            default = "(required)" if option["required"] else cell(option["default"])
            lines.append(f"| {names} | {value} | {default} | {cell(option['description'])} |")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--bin", required=True, help="folder of the built fvg-* apps")
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", type=pathlib.Path, help="write the table to this file")
    mode.add_argument("--check", type=pathlib.Path, help="fail when this file is out of date or the apps disagree")
    args = parser.parse_args()
    apps = [dump(args.bin, app) for app in APPS]
    problems, by_name = check(apps)
    text = table(apps, by_name)
    if args.write:
        args.write.write_text(text)
    elif not args.check.exists() or args.check.read_text() != text:
        problems.append(f"{args.check} is out of date: run scripts/cli_table.py --bin BUILD/bin --write {args.check}")
    for problem in problems:
        print(f"cli_table.py: error: {problem}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
