#!/usr/bin/env bash
# Thread scaling of `ppctl study`: a 200-run study of the paper's proposed case (Dormand–Prince,
# rtol 1e-6) with one worker thread and with two, alternated three times in one sitting, so the
# ratio of the medians is taken on the same machine in the same minutes. Prints both medians and
# their ratio. Usage: bash crates/ppctl/benches/study_threads.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/../../.."
runs=${1:-200}
cargo build --release -p ppctl -q
bin=${CARGO_TARGET_DIR:-target}/release/ppctl
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/study.toml" <<TOML
scenario = "$PWD/scenarios/paper-proposed.toml"
[study]
seed = 9
runs = $runs
set = ["simulation.integrator=dopri5", "simulation.rtol=1e-6"]
[study.vary]
"plant.mass" = { uniform = [0.8, 1.2] }
TOML
time_one() { # threads round
  local start end
  start=$(date +%s.%N)
  "$bin" study "$work/study.toml" --out "$work/out-$1-$2" --threads "$1" --no-plots >/dev/null 2>&1
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }'
}
one=(); two=()
for round in 1 2 3; do
  one+=("$(time_one 1 "$round")")
  two+=("$(time_one 2 "$round")")
done
median() { printf '%s\n' "$@" | sort -g | sed -n 2p; }
m1=$(median "${one[@]}"); m2=$(median "${two[@]}")
echo "runs: $runs"
echo "1 thread:  ${one[*]} s (median $m1)"
echo "2 threads: ${two[*]} s (median $m2)"
echo "speed-up:  $(awk -v a="$m1" -v b="$m2" 'BEGIN { printf "%.3f", a / b }')"
