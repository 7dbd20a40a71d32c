#!/usr/bin/env bash
# Regenerates the committed seed inputs of the fuzz harnesses from the
# release build (build/uavform) and ffmpeg:
#   seeds/run_folder/*.run   small run folders, packed as fuzz_run_folder
#                            reads them: trajectory.csv NUL w.csv NUL summary.json
#   seeds/png/*.png          tiny frames in every PNG colour type ReadPng expands
# The scene seeds are scenes/*.toml themselves. Usage: tests/fuzz/make_seeds.sh
set -euo pipefail
cd "$(dirname "$0")"
here=$PWD
exe=$here/../../build/uavform
[ -x "$exe" ] || { echo "make_seeds: build the release binary first (scripts/test.sh)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

scene() {  # name t_end_s output_rate_hz extra-uav-lines
  cat > "$work/$1.toml" <<TOML
name = "$1"
[simulation]
t_end_s = $2
output_rate_hz = $3
[formation]
slots_m = [[-20.0, 20.0, 0.0], [-20.0, -20.0, 0.0]]
[[uav]]
id = "a"
position_m = [0.0, 0.0, 500.0]
[[uav]]
id = "b"
position_m = [-10.0, 5.0, 500.0]
$4
TOML
}
scene two 0.2 10 ""
scene three 0.5 10 $'[[uav]]\nid = "c"\nposition_m = [-15.0, -25.0, 505.0]'
scene slow 0.3 10 $'[[uav]]\nid = "c"\nposition_m = [-15.0, -25.0, 505.0]\nspeed_mps = 9.0'

mkdir -p seeds/run_folder seeds/png
for s in two three slow; do
  "$exe" simulate "$work/$s.toml" --out "$work/run_$s" > /dev/null 2>&1 || [ $? -eq 3 ]  # slow stops early
  { cat "$work/run_$s/trajectory.csv"; printf '\0'; cat "$work/run_$s/w.csv"; printf '\0'; cat "$work/run_$s/summary.json"; } \
    > "seeds/run_folder/$s.run"
done
# trajectory.csv alone, as another simulator might write it.
cp "$work/run_two/trajectory.csv" seeds/run_folder/trajectory_only.run

"$exe" render "$work/run_two" --out "$work/frames" --size 16x16 --view inertial --no-stills > /dev/null
frame="$work/frames/frames/inertial/frame_000000.png"
cp "$frame" seeds/png/rgb.png
for fmt in gray gray16be pal8 rgba rgb48be ya8 monob; do
  ffmpeg -nostdin -loglevel error -y -i "$frame" -pix_fmt "$fmt" "seeds/png/$fmt.png"
done
ls -l seeds/run_folder seeds/png
