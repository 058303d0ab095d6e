#!/usr/bin/env bash
# Thread scaling of `ppctl tune`: a 200-evaluation tune of the proposed law's gains, filter and
# observer on the paper's case (Dormand–Prince, rtol 1e-6), with one worker thread and with
# two, alternated three times in one sitting, so the ratio of the medians is taken on the same
# machine in the same minutes. Prints both medians and their ratio.
# Usage: bash crates/ppctl/benches/tune_threads.sh [BUDGET]
set -euo pipefail
cd "$(dirname "$0")/../../.."
budget=${1:-200}
cargo build --release -p ppctl -q
bin=${CARGO_TARGET_DIR:-target}/release/ppctl
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/tune.toml" <<TOML
scenario = "$PWD/scenarios/paper-proposed.toml"
[tune]
seed = 1
budget = $budget
set = ["simulation.integrator=dopri5", "simulation.rtol=1e-6"]
objective = { iae = 1.0, control_total_variation = 0.001 }
[tune.parameters]
"controller.k" = { min = 0.5, max = 50.0, scale = "log" }
"controller.tau" = { min = 5.0, max = 200.0, scale = "log" }
"controller.observer.c1" = { min = 0.5, max = 50.0, scale = "log" }
"controller.observer.c2" = { min = 0.5, max = 50.0, scale = "log" }
[tune.constraints]
peak_abs_u = { max = 25.0 }
TOML
time_one() { # threads round
  local start end
  start=$(date +%s.%N)
  "$bin" tune "$work/tune.toml" --out "$work/out-$1-$2" --threads "$1" --no-plots >/dev/null 2>&1
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }'
}
one=(); two=()
for round in 1 2 3; do
  one+=("$(time_one 1 "$round")")
  two+=("$(time_one 2 "$round")")
done
cmp -s "$work/out-1-1/evaluations.csv" "$work/out-2-1/evaluations.csv" \
  || { echo "one and two threads wrote different evaluations" >&2; exit 1; }
median() { printf '%s\n' "$@" | sort -g | sed -n 2p; }
m1=$(median "${one[@]}"); m2=$(median "${two[@]}")
echo "budget: $budget"
echo "1 thread:  ${one[*]} s (median $m1)"
echo "2 threads: ${two[*]} s (median $m2)"
echo "speed-up:  $(awk -v a="$m1" -v b="$m2" 'BEGIN { printf "%.3f", a / b }')"
