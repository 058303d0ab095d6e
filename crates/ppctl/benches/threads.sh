#!/usr/bin/env bash
# Thread scaling of `ppctl study` or `ppctl tune` on the paper's proposed case (Dormand–Prince,
# rtol 1e-6): with one worker thread and with two, alternated three times in one sitting, so the
# ratio of the medians is taken on the same machine in the same minutes. Prints both medians and
# their ratio, and checks that one and two threads wrote the same results.
#   study N: a study of N runs (default 200), the arm's mass drawn
#   tune N:  a tune of N evaluations (default 200) of the law's gains, filter and observer
# Usage: bash crates/ppctl/benches/threads.sh study|tune [N]
set -euo pipefail
cd "$(dirname "$0")/../../.."
what=${1:?study or tune}
n=${2:-200}
cargo build --release -p ppctl -q
bin=${CARGO_TARGET_DIR:-target}/release/ppctl
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
dopri='"simulation.integrator=dopri5", "simulation.rtol=1e-6"'
case $what in
  study)
    result=runs.csv
    cat > "$work/file.toml" <<TOML
scenario = "$PWD/scenarios/paper-proposed.toml"
[study]
seed = 9
runs = $n
set = [$dopri]
[study.vary]
"plant.mass" = { uniform = [0.8, 1.2] }
TOML
    ;;
  tune)
    result=evaluations.csv
    cat > "$work/file.toml" <<TOML
scenario = "$PWD/scenarios/paper-proposed.toml"
[tune]
seed = 1
budget = $n
set = [$dopri]
objective = { iae = 1.0, control_total_variation = 0.001 }
[tune.parameters]
"controller.k" = { min = 0.5, max = 50.0, scale = "log" }
"controller.tau" = { min = 5.0, max = 200.0, scale = "log" }
"controller.observer.c1" = { min = 0.5, max = 50.0, scale = "log" }
"controller.observer.c2" = { min = 0.5, max = 50.0, scale = "log" }
[tune.constraints]
peak_abs_u = { max = 25.0 }
TOML
    ;;
  *) echo "study or tune, not $what" >&2; exit 2 ;;
esac
time_one() { # threads round
  local start end
  start=$(date +%s.%N)
  "$bin" "$what" "$work/file.toml" --out "$work/out-$1-$2" --threads "$1" --no-plots >/dev/null 2>&1
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }'
}
one=(); two=()
for round in 1 2 3; do
  one+=("$(time_one 1 "$round")")
  two+=("$(time_one 2 "$round")")
done
cmp -s "$work/out-1-1/$result" "$work/out-2-1/$result" \
  || { echo "one and two threads wrote different $result" >&2; exit 1; }
median() { printf '%s\n' "$@" | sort -g | sed -n 2p; }
m1=$(median "${one[@]}"); m2=$(median "${two[@]}")
echo "$what: $n"
echo "1 thread:  ${one[*]} s (median $m1)"
echo "2 threads: ${two[*]} s (median $m2)"
echo "speed-up:  $(awk -v a="$m1" -v b="$m2" 'BEGIN { printf "%.3f", a / b }')"
