#!/usr/bin/env bash
# Fuzzes every reader: builds the libFuzzer targets (tests/fuzz/) with clang 14, ASan and UBSan
# in build-fuzz/, makes their seed corpora (build-fuzz/corpus/TARGET/) from the project's own
# writers and real recordings, replays tests/fuzz/regressions/TARGET/, runs each target, and
# prints a table (also build-fuzz/fuzz-report.md). Exits 1 when a target left a crash, leak,
# timeout or out-of-memory input (build-fuzz/artifacts/TARGET/) or a regression input fails.
#
# Usage: scripts/fuzz.sh [SECONDS]            each target for SECONDS (default 60)
#        scripts/fuzz.sh --runs N [SECONDS]   each target for N inputs (or SECONDS, if sooner)
# Options: --parallel N     N targets at once (default 1; one core each)
#          --strict         an exception type the reader's header does not document is a crash
#          --no-cli-seeds   skip the seeds the command line writes (no forsense3d build)
#          --workers N      N processes a target on its shared corpus, N inputs each --runs/N
#                           (default 1); the report sums their executions and rates
# The documented campaign (docs/bad-input.md): scripts/fuzz.sh --runs 1000000 7200 --parallel 2
# FORSENSE3D_FUZZ_TARGETS="ros1_bag mcap" fuzzes only those; FORSENSE3D_FUZZ_BUILD_DIR moves
# build-fuzz/; FORSENSE3D_JOBS sets the build's parallelism.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FORSENSE3D_FUZZ_BUILD_DIR:-$root/build-fuzz}"
real="$root/../shared/data/real"

seconds=""
runs=""
parallel=1
workers=1
strict=0
cli_seeds=1
while [ $# -gt 0 ]; do
  case "$1" in
    --runs)
      if [ $# -lt 2 ]; then
        echo "fuzz: error: --runs needs a number of inputs" >&2
        exit 2
      fi
      runs="$2"
      shift 2
      ;;
    --runs=*)
      runs="${1#--runs=}"
      shift
      ;;
    --parallel)
      if [ $# -lt 2 ] || [[ ! "$2" =~ ^[1-9][0-9]*$ ]]; then
        echo "fuzz: error: --parallel needs a number of targets" >&2
        exit 2
      fi
      parallel="$2"
      shift 2
      ;;
    --workers)
      if [ $# -lt 2 ] || [[ ! "$2" =~ ^[1-9][0-9]*$ ]]; then
        echo "fuzz: error: --workers needs a number of processes" >&2
        exit 2
      fi
      workers="$2"
      shift 2
      ;;
    --strict)
      strict=1
      shift
      ;;
    --no-cli-seeds)
      cli_seeds=0
      shift
      ;;
    -h | --help)
      sed -n '2,20p' "$0"
      exit 0
      ;;
    *)
      if [[ ! "$1" =~ ^[0-9]+$ ]]; then
        echo "fuzz: error: unknown argument \"$1\" (scripts/fuzz.sh [SECONDS] [--runs N])" >&2
        exit 2
      fi
      seconds="$1"
      shift
      ;;
  esac
done
if [ -n "$runs" ] && [[ ! "$runs" =~ ^[0-9]+$ ]]; then
  echo "fuzz: error: --runs needs a number of inputs" >&2
  exit 2
fi
# Each worker's share of --runs (rounded up), so that the workers' total is at least N.
per_worker_runs=""
if [ -n "$runs" ]; then per_worker_runs=$(((runs + workers - 1) / workers)); fi
if [ -n "$runs" ] && [ -n "$seconds" ]; then
  budget=(-runs="$per_worker_runs" -max_total_time="$seconds")
  each="$runs inputs or $seconds s"
elif [ -n "$runs" ]; then
  budget=(-runs="$per_worker_runs")
  each="$runs inputs"
else
  seconds="${seconds:-60}"
  budget=(-max_total_time="$seconds")
  each="$seconds s"
fi

# Each target's limits: the largest input, the process's memory and one allocation (MB). The
# recording targets allow what the readers' default decompression limits may legitimately take.
# The slowest first, so that --parallel's last targets are short ones.
#          name               max_len  rss_mb  malloc_mb
table=(
  "results_db 131072 2048 512"
  "ros1_bag 131072 2560 512"
  "recording 131072 3072 1024"
  "decompress 65536 2048 512"
  "xyz 65536 2048 256"
  "stray 262144 2048 512"
  "log_products 65536 2048 256"
  "rosbag2_db3 262144 2560 1024"
  "frames_csv 65536 2048 256"
  "depth_png 262144 2048 512"
  "mcap 1048576 2560 512"
  "rgb_image 262144 2048 512"
  "results_csv 65536 2048 256"
  "results_json 262144 2048 256"
  "qsm_reference 65536 2048 256"
  "ply 262144 2048 512"
  "tum 65536 2048 512"
  "scanner3d 65536 2048 512"
  "rosbag2_metadata 65536 2048 512"
  "las 262144 2048 512"
  "pcd 65536 2048 512"
  "truth_json 65536 2048 256"
  "capture_json 65536 2048 256"
  "scene_json 65536 2048 256"
  "tags 65536 2048 256"
  "gps 65536 2048 256"
  "chord_lut 65536 2048 256"
  "ros_messages 65536 2048 256"
)
selected=()
for row in "${table[@]}"; do
  name="${row%% *}"
  if [ -z "${FORSENSE3D_FUZZ_TARGETS:-}" ] || [[ " $FORSENSE3D_FUZZ_TARGETS " == *" $name "* ]]; then
    selected+=("$row")
  fi
done
if [ ${#selected[@]} -eq 0 ]; then
  echo "fuzz: error: FORSENSE3D_FUZZ_TARGETS names no target (known: ${table[*]%% *})" >&2
  exit 2
fi

# ---- clang 14, and the build ----------------------------------------------------------------
"$root/scripts/setup.sh" --fuzz </dev/null
if [ ! -f "$build/build.ninja" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja \
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -gline-tables-only" \
    "-DCMAKE_C_FLAGS_RELEASE=-O1 -gline-tables-only" -DFORSENSE3D_FUZZ=ON -DFORSENSE3D_BUILD_TESTS=OFF \
    -DFORSENSE3D_BUILD_BENCHMARKS=OFF
fi
build_targets=(forsense3d_fuzz_seeds)
for row in "${selected[@]}"; do build_targets+=("fuzz_${row%% *}"); done
[ "$cli_seeds" = 1 ] && build_targets+=(forsense3d_cli)
jobs="${FORSENSE3D_JOBS:-$(nproc)}"
cmake --build "$build" --target "${build_targets[@]}" -- -j "$jobs"

# The sanitizers: every report fatal, with its stack.
export ASAN_OPTIONS="halt_on_error=1:print_stacktrace=1:detect_leaks=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:report_error_type=1"
# As in scripts/test.sh --sanitize: dlclose a no-op, so that what a library loaded and unloaded
# on the way holds is still named (and reachable), not reported from an unknown module.
cc -shared -fPIC -O1 -o "$build/keep_libraries_loaded.so" \
  "$root/tests/sanitize/keep_libraries_loaded.c"
export LD_PRELOAD="$build/keep_libraries_loaded.so"
for s in llvm-symbolizer-14 /usr/lib/llvm-14/bin/llvm-symbolizer llvm-symbolizer; do
  if command -v "$s" >/dev/null 2>&1; then
    ASAN_SYMBOLIZER_PATH="$(command -v "$s")"
    export ASAN_SYMBOLIZER_PATH
    break
  fi
done
if [ "$strict" = 1 ]; then export FORSENSE3D_FUZZ_STRICT=1; fi

# ---- seed corpora ---------------------------------------------------------------------------
corpus="$build/corpus"
artifacts="$build/artifacts"
logs="$build/logs"
work="$build/seed-work"
rm -rf "$work" "$logs" "$artifacts.previous"
if [ -d "$artifacts" ]; then mv "$artifacts" "$artifacts.previous"; fi
mkdir -p "$corpus" "$artifacts" "$logs" "$work"

# seed TARGET LABEL FILE [SELECTOR]: FILE (when it exists) as a seed, after SELECTOR's byte for
# the targets whose first byte picks a file or a decoder.
seed() {
  local target="$1" label="$2" file="$3" selector="${4:-}"
  local out="$corpus/$target/seed-$label"
  [ -f "$file" ] || return 0
  mkdir -p "$corpus/$target"
  rm -f "$out"  # a copy, writable, whatever the source's mode
  if [ -n "$selector" ]; then
    { printf '%b' "\\x$(printf %02x "$selector")"; cat "$file"; } >"$out"
  else
    cat "$file" >"$out"
  fi
}
# seed_head TARGET LABEL FILE BYTES: the first BYTES of FILE, cut back to a whole line.
seed_head() {
  local target="$1" label="$2" file="$3" bytes="$4"
  [ -f "$file" ] || return 0
  mkdir -p "$corpus/$target"
  rm -f "$corpus/$target/seed-$label"
  head -c "$bytes" "$file" | sed '$d' >"$corpus/$target/seed-$label"
}

echo "fuzz: seeds from the project's writers"
# Leaks at a tool's exit are not what this step looks for; any other report still fails it.
seed_env=(env ASAN_OPTIONS="${ASAN_OPTIONS}:detect_leaks=0")
"${seed_env[@]}" "$build/tests/fuzz/forsense3d_fuzz_seeds" "$corpus"

ex="$root/datasets/examples/iphone-single"
seed capture_json example "$ex/capture.json"
seed frames_csv example "$ex/frames.csv"
seed truth_json example "$ex/truth.json"
seed depth_png example "$ex/depth/000000.png"
seed depth_png d455 "$root/datasets/examples/d455-single/depth/000000.png"
seed scene_json example "$root/datasets/examples/d455-single/scene.json"

if [ "$cli_seeds" = 1 ]; then
  echo "fuzz: seeds from the command line (forsense3d synth, convert, measure)"
  cli() {
    if ! "${seed_env[@]}" timeout 900 "$build/tools/forsense3d" "$@" >>"$logs/seeds.log" 2>&1; then
      echo "fuzz: warning: forsense3d $1 failed (see $logs/seeds.log); its seeds are left out" >&2
      return 1
    fi
  }
  if cli synth --walkby --sensors iphone-lidar --trees 3 --frames 4 --seed 5 --overwrite \
    --out "$work/walkby"; then
    seed capture_json walkby "$work/walkby/capture.json"
    seed frames_csv walkby "$work/walkby/frames.csv"
    seed truth_json walkby "$work/walkby/truth.json"
    seed scene_json walkby "$work/walkby/scene.json"
    if cli convert "$work/walkby" --to stray --out "$work/stray" --quiet; then
      seed stray odometry "$work/stray/odometry.csv" 0
      seed stray camera-matrix "$work/stray/camera_matrix.csv" 1
      if [ "$(wc -c <"$work/stray/rgb.mp4" 2>/dev/null || echo 0)" -le 262144 ]; then
        seed stray rgb-mp4 "$work/stray/rgb.mp4" 3
      fi
      seed stray confidence "$work/stray/confidence/000000.png" 5
      seed stray depth "$work/stray/depth/000000.png" 6
    fi
  fi
  for c in lz4 bz2 none; do
    if cli convert "$ex" --out "$work/example-$c.bag" --compression "$c" --quiet; then
      seed ros1_bag "example-$c" "$work/example-$c.bag"
      seed recording "example-$c" "$work/example-$c.bag"
    fi
  done
  if cli measure "$ex" --out "$work/measure" --db "$work/results.db" --quiet; then
    seed results_csv frames "$work/measure/frames.csv" 0
    seed results_csv trees "$work/measure/trees.csv" 1
    seed results_csv profiles "$work/measure/profiles.csv" 2
    seed results_csv logs "$work/measure/logs.csv" 3
    seed results_json measure "$work/measure/results.json"
    seed results_db measure "$work/results.db"
    for ply in "$work"/measure/stem_*.ply; do seed ply "measure-$(basename "$ply" .ply)" "$ply"; done
  fi
fi

echo "fuzz: seeds from real recordings ($real, read in place)"
sdk="$real/realsense-sdk/single_depth_color_640x480.bag"
if [ -f "$sdk" ]; then
  seed ros1_bag realsense-sdk "$sdk"
  seed recording realsense-sdk "$sdk"
  head -c 65536 "$sdk" >"$work/sdk-64k.bag"
  head -c 524288 "$sdk" >"$work/sdk-cut.bag"
  for t in ros1_bag recording; do
    seed "$t" realsense-sdk-64k "$work/sdk-64k.bag"
    seed "$t" realsense-sdk-cut "$work/sdk-cut.bag"
  done
  cat "$real/realsense-sdk/LICENSE" >"$corpus/LICENSE.realsense-sdk"
else
  echo "fuzz: warning: $sdk not found; the ROS 1 bag targets start from the project's bags" >&2
fi
for d in "$real"/holcomb-tof/holcomb-s1-c17 "$real"/holcomb-tof/holcomb-s2-c22; do
  [ -d "$d" ] || continue
  seed capture_json "$(basename "$d")" "$d/capture.json"
  seed truth_json "$(basename "$d")" "$d/truth.json"
  seed depth_png "$(basename "$d")" "$d/depth/000000.png"
  cat "$real/holcomb-tof/LICENSE" >"$corpus/LICENSE.holcomb-tof"
done
las="$real/archi/Tree_1_point_cloud.las"
if [ -f "$las" ]; then
  # A real LAS 1.2 (point format 3) cut to 64 KiB, its point count made to fit, and cut as is.
  offset=$(od -An -tu4 -j96 -N4 "$las" | tr -d ' ')
  record=$(od -An -tu2 -j105 -N2 "$las" | tr -d ' ')
  n=$(((65536 - offset) / record))
  head -c $((offset + n * record)) "$las" >"$work/archi.las"
  printf '%b' "$(printf '\\x%02x' $((n & 255)) $(((n >> 8) & 255)) $(((n >> 16) & 255)) \
    $(((n >> 24) & 255)))" |
    dd of="$work/archi.las" bs=1 seek=107 conv=notrunc status=none
  seed las archi "$work/archi.las"
  head -c 65536 "$las" >"$work/archi-cut.las"
  seed las archi-cut "$work/archi-cut.las"
fi
seed_head xyz rtwig "$real/rtwig/cloud.txt" 65536
seed_head xyz treels-pine "$real/treels/pine.xyz" 65536
seed_head qsm_reference archi "$real/archi/Tree_1_TreeQSM.txt" 32768
seed_head qsm_reference rtwig "$real/rtwig/QSM.csv" 32768

# ---- regressions, then fuzzing --------------------------------------------------------------
regressions_failed=()
# fuzz_one NAME MAX_LEN RSS_MB MALLOC_MB: replays NAME's regression inputs, then fuzzes it.
fuzz_one() {
  local name="$1" max_len="$2" rss="$3" malloc="$4"
  local bin="$build/tests/fuzz/fuzz_$name"
  local limits=(-max_len="$max_len" -timeout=1 -rss_limit_mb="$rss" -malloc_limit_mb="$malloc")
  mkdir -p "$corpus/$name" "$artifacts/$name"
  local regressions=("$root/tests/fuzz/regressions/$name"/*)
  rm -f "$logs/$name.regressions-failed"
  if [ -e "${regressions[0]}" ]; then
    if ! "$bin" "${limits[@]}" "${regressions[@]}" >"$logs/$name.regressions.log" 2>&1; then
      echo "fuzz: $name: a regression input fails again (see $logs/$name.regressions.log)" >&2
      touch "$logs/$name.regressions-failed"
    fi
  fi
  echo "fuzz: $name ($each, $workers process(es))"
  local w
  for ((w = 1; w <= workers; w++)); do
    "$bin" "${limits[@]}" "${budget[@]}" -print_final_stats=1 -detect_leaks=1 \
      -artifact_prefix="$artifacts/$name/" "$corpus/$name" >"$logs/$name.$w.log" 2>&1 &
  done
  wait || true
}
running=0
for row in "${selected[@]}"; do
  read -r name max_len rss malloc <<<"$row"
  if [ "$running" -ge "$parallel" ]; then
    wait -n || true
    running=$((running - 1))
  fi
  fuzz_one "$name" "$max_len" "$rss" "$malloc" &
  running=$((running + 1))
done
wait || true
for row in "${selected[@]}"; do
  name="${row%% *}"
  if [ -e "$logs/$name.regressions-failed" ]; then regressions_failed+=("$name"); fi
done

# ---- report ---------------------------------------------------------------------------------
report="$build/fuzz-report.md"
# final_stat NAME STAT: libFuzzer's stat::STAT at the end of each of target NAME's logs, summed
# (peak_rss_mb: the largest); empty when no log printed it.
final_stat() {
  local w v out=""
  for ((w = 1; w <= workers; w++)); do
    v=$({ grep -a "^stat::$2:" "$logs/$1.$w.log" 2>/dev/null || true; } | tail -1 | awk '{print $2}')
    [ -n "$v" ] || continue
    if [ -z "$out" ]; then
      out="$v"
    elif [ "$2" = peak_rss_mb ]; then
      out=$((v > out ? v : out))
    else
      out=$((out + v))
    fi
  done
  echo "$out"
}
total=0
line() { printf '%-18s %12s %8s %14s %8s\n' "$@"; }
{
  echo "# Fuzzing report"
  echo
  echo "$(date -u +%Y-%m-%d) at $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?'):" \
    "$each a target in $workers process(es), $(clang++-14 --version | head -1)," \
    "ASan, UBSan and LeakSanitizer${FORSENSE3D_FUZZ_STRICT:+, --strict}."
  echo
  echo "| target | executions | exec/s | peak RSS (MB) | crashes |"
  echo "|---|---:|---:|---:|---:|"
} >"$report"
echo
line target executions exec/s "peak RSS (MB)" crashes
for row in "${selected[@]}"; do
  name="${row%% *}"
  execs=$(final_stat "$name" number_of_executed_units)
  rate=$(final_stat "$name" average_exec_per_sec)
  rss=$(final_stat "$name" peak_rss_mb)
  found=$(find "$artifacts/$name" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' \
    -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  total=$((total + found))
  line "$name" "${execs:--}" "${rate:--}" "${rss:--}" "$found"
  echo "| $name | ${execs:--} | ${rate:--} | ${rss:--} | $found |" >>"$report"
done
if [ ${#regressions_failed[@]} -gt 0 ]; then
  echo >>"$report"
  echo "Regression inputs that fail again: ${regressions_failed[*]}." >>"$report"
fi
echo
echo "fuzz: report in $report; logs in $logs/"
if [ "$total" -gt 0 ] || [ ${#regressions_failed[@]} -gt 0 ]; then
  echo "fuzz: $total input(s) found in $artifacts/ (reproduce: $build/tests/fuzz/fuzz_TARGET" \
    "FILE; once fixed, keep each as tests/fuzz/regressions/TARGET/NAME)" >&2
  exit 1
fi
echo "fuzz: no crash, leak, timeout or out-of-memory input"
