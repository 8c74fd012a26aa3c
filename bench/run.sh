#!/usr/bin/env bash
# The benchmark, from a fresh machine: bench/run.sh [--quick|--full] [--openblas] [harness options]
#
# 1. makes the virtualenv bench/.venv with the pinned peers (bench/requirements.txt);
# 2. builds `lmi` and `gms-bench` in release (CARGO_TARGET_DIR, default ./target);
#    with --openblas also installs Debian's libopenblas-dev and libgfortran-12-dev (apt-get)
#    and builds a second `lmi` with `--features openblas` into "$CARGO_TARGET_DIR-openblas"
#    (or LMI_OPENBLAS_TARGET_DIR);
# 3. writes the GMS multi-element data (bench/data), runs bench/harness.py (results in
#    bench/out/results.json) and bench/report.py (BENCHMARKS.md, bench/plots/).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
cd "$root"

openblas=0
args=()
for a in "$@"; do
  case "$a" in
    --openblas) openblas=1 ;;
    *) args+=("$a") ;;
  esac
done

python="${PYTHON:-python3}"
venv="$here/.venv"
if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check -r "$here/requirements.txt"

target="${CARGO_TARGET_DIR:-$root/target}"
CARGO_TARGET_DIR="$target" cargo build --release -p lmi --bin lmi
CARGO_TARGET_DIR="$target" cargo build --release -p gms-sim --bin gms-bench
extra=()
if [ "$openblas" = 1 ]; then
  if ! dpkg -s libopenblas-dev libgfortran-12-dev >/dev/null 2>&1; then
    apt-get update -qq && apt-get install -y -qq libopenblas-dev libgfortran-12-dev
  fi
  obtarget="${LMI_OPENBLAS_TARGET_DIR:-$target-openblas}"
  CARGO_TARGET_DIR="$obtarget" cargo build --release -p lmi --bin lmi --features openblas
  extra+=(--lmi-openblas "$obtarget/release/lmi")
fi

"$venv/bin/python" "$here/gms_data.py" "$here/data"
"$venv/bin/python" "$here/harness.py" --lmi "$target/release/lmi" \
  --gms-bench "$target/release/gms-bench" --python "$venv/bin/python" \
  ${extra[@]+"${extra[@]}"} ${args[@]+"${args[@]}"}
"$venv/bin/python" "$here/report.py" "$here/out/results.json"
