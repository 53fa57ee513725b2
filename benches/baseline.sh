#!/usr/bin/env bash
# The pipeline workload with the baseline renderer and this tree's, interleaved.
#
# Baseline: the `facevo` binary of commit $FACEVO_BASELINE (default fd5ec62, the expressive
# head's merge, before levels of detail), built from `git archive` of that commit into
# target/baseline (once; later runs reuse it). Both binaries run the same command on the same
# population — `facevo render pop.tsv -o DIR -q --force` of `facevo random -n 10 --seed 1`,
# 256², frame cap 10, GIF — so the comparison covers the whole CLI pipeline, not a re-creation
# of it. Runs alternate baseline / new / each variant, $FACEVO_BENCH_ROUNDS times (default 3),
# so load on a shared machine hits all of them alike; the fastest round of each counts for wall
# time, the median for CPU seconds. Variants are this tree's binary with extra flags,
# $FACEVO_BENCH_VARIANTS separated by `;` (default `--lod full`), e.g.
# FACEVO_BENCH_VARIANTS='--lod full;--lod 8000;--msaa 1' for the speed-against-look table.
#
# Called by `cargo bench --bench pipeline` (FACEVO_BENCH_BASELINE=0 skips it); runs alone too:
# `benches/baseline.sh`. Prints a table and one JSON line.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
base_rev=${FACEVO_BASELINE:-fd5ec62}
rounds=${FACEVO_BENCH_ROUNDS:-3}
base_dir="$root/target/baseline"
base_bin="$base_dir/release/facevo"
if [[ ! -x "$base_bin" || "$(cat "$base_dir/REV" 2>/dev/null)" != "$base_rev" ]]; then
    echo "building the baseline facevo at $base_rev into $base_dir (once)" >&2
    rm -rf "$base_dir/src-tree"
    mkdir -p "$base_dir/src-tree"
    git -C "$root" archive "$base_rev" | tar -x -C "$base_dir/src-tree"
    (cd "$base_dir/src-tree" && CARGO_TARGET_DIR="$base_dir" cargo build --release --locked --bin facevo >&2)
    echo "$base_rev" > "$base_dir/REV"
fi
(cd "$root" && cargo build --release --locked --bin facevo >&2)
new_bin="$root/target/release/facevo"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$new_bin" random -n 10 --seed 1 -o "$work/pop.tsv"

# One run: wall, user and system seconds; frames and GIF bytes from its manifest.
run() {
    local name=$1 bin=$2
    shift 2
    local out="$work/out-$name"
    rm -rf "$out"
    /usr/bin/time -f "%e %U %S" -o "$work/time" "$bin" render "$work/pop.tsv" -o "$out" -q --force "$@"
    python3 - "$out/manifest.json" "$work/time" "$name" >>"$work/rows" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
wall, user, system = map(float, open(sys.argv[2]).read().split()[-3:])
frames = sum(e["frames"] for e in m["individuals"])
gif = sum(o["bytes"] for e in m["individuals"] for o in e["outputs"] if o["format"] == "gif")
print(sys.argv[3], wall, user + system, frames, gif)
PY
}
: >"$work/rows"
IFS=';' read -r -a variants <<<"${FACEVO_BENCH_VARIANTS:---lod full}"
for ((r = 1; r <= rounds; r++)); do
    run baseline "$base_bin"
    run new "$new_bin"
    for v in "${variants[@]}"; do
        read -r -a flags <<<"$v"
        # The run's name is its flags without spaces: `new--lod8000`.
        run "new${v// /}" "$new_bin" "${flags[@]}"
    done
done
python3 - "$work/rows" "$base_rev" "$rounds" <<'PY'
import json, sys
rows = [l.split() for l in open(sys.argv[1])]
print("every run, in order (name, wall s, CPU s, frames, GIF bytes):")
for r in rows:
    print("  " + " ".join(r))
import statistics
runs = {}
for name, wall, cpu, frames, gif in rows:
    runs.setdefault(name, []).append((float(wall), float(cpu), int(frames), int(gif)))
# Wall: the fastest round (load only ever slows a round down). CPU seconds: the median round
# (on a loaded machine the process's own work is steadier than its wall time).
best = {}
for name, rs in runs.items():
    w = min(rs)
    best[name] = {"wall": w[0], "cpu": statistics.median(r[1] for r in rs), "frames": w[2], "gif": w[3]}
print(f"facevo render of random -n 10 --seed 1 (256², frame cap 10, GIF), {sys.argv[3]} rounds, interleaved")
print(f"{'binary':<28}{'best wall s':>12}{'median CPU s':>14}{'frames/s':>10}{'CPU ms/frame':>14}"
      f"{'GIF B/frame':>13}{'× baseline, wall / CPU':>25}")
base, new = best["baseline"], best["new"]
for name in best:
    b = best[name]
    label = f"{name} ({sys.argv[2]})" if name == "baseline" else name
    print(f"{label:<28}{b['wall']:>12.2f}{b['cpu']:>14.2f}{b['frames']/b['wall']:>10.2f}"
          f"{1e3*b['cpu']/b['frames']:>14.1f}{b['gif']/b['frames']:>13.0f}"
          f"{base['wall']/b['wall']:>18.2f} / {base['cpu']/b['cpu']:.2f}")
ratio = base["wall"] / new["wall"]
cpu_ratio = base["cpu"] / new["cpu"]
print(f"new / baseline frames/s (best wall)          {ratio:.2f}")
print(f"new / baseline frames per CPU s (median)     {cpu_ratio:.2f}")
print(json.dumps({
    "baseline": sys.argv[2],
    "baseline_fps": round(base["frames"] / base["wall"], 3),
    "new_fps": round(new["frames"] / new["wall"], 3),
    "variants": {
        name: {
            "fps": round(b["frames"] / b["wall"], 3),
            "fps_ratio": round(base["wall"] / b["wall"], 3),
            "cpu_ratio": round(base["cpu"] / b["cpu"], 3),
        }
        for name, b in best.items() if name not in ("baseline", "new")
    },
    "fps_ratio": round(ratio, 3),
    "cpu_ratio": round(cpu_ratio, 3),
    "baseline_gif_bytes_per_frame": round(base["gif"] / base["frames"]),
    "new_gif_bytes_per_frame": round(new["gif"] / new["frames"]),
}))
PY
