#!/usr/bin/env bash
# ./run.sh [FILE|DIR]: install what is missing, build Release into build/, open the workbench on the
# given volume (default: the built-in phantom). With no display, run a few frames under xvfb-run and
# write build/run-screenshot.png.
set -euo pipefail
cd "$(dirname "$0")"
scripts/setup.sh build Release
input=${1:-phantom}
if [[ -z ${DISPLAY:-} ]]; then
    shot="$PWD/build/run-screenshot.png"
    xvfb-run -a -s "-screen 0 1280x800x24" build/app/focal "$input" --frames 60 --screenshot "$shot"
    echo "screenshot: $shot"
else
    exec build/app/focal "$input"
fi
