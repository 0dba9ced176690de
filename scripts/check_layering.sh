#!/usr/bin/env bash
# The include layering of docs/DEVELOPING.md, checked on every build: each renderer folder includes
# only the folders below it, the renderer includes no io/ or app/ header and no GUI, GL (outside
# gl/), ITK or JSON header, io/ includes no app/ header, app/core and app/gui include no app/cli/
# header and app/core no app/gui/ one. Prints each violation; exits 1 on any.
set -uo pipefail
root=${1:-$(dirname "$0")/..}
cd "$root" || exit 2
declare -A allowed=(
    [core]=""
    [features]="core"
    [classify]="core"
    [focal]="core"
    [sampling]="core classify"
    [cache]="core classify"
    [integrate]="core features classify focal sampling cache"
    [eval]="core"
    [synthetic]="core"
    [api]="core features classify focal cache"
    [cpu]="api core features classify focal sampling cache integrate"
    [gl]="api core features classify focal sampling cache cpu"
)
bad=0
report() { echo "layering: $1" >&2; bad=1; }
for file in $(find renderer -name '*.h' -o -name '*.cpp' -o -name '*.glsl' | sort); do
    rel=${file#renderer/}
    folder=${rel%%/*}
    [[ $rel == */* ]] || folder=api
    [[ -v allowed[$folder] ]] || { report "$file: folder renderer/$folder has no layering rule"; continue; }
    while IFS= read -r inc; do
        target=${inc#renderer/}
        tfolder=${target%%/*}
        [[ $target == */* ]] || tfolder=api
        [[ $tfolder == "$folder" ]] && continue
        [[ " ${allowed[$folder]} " == *" $tfolder "* ]] ||
            report "$file includes $inc: renderer/$folder may include only: ${allowed[$folder]:-itself}"
    done < <(grep -ohE '^#include "renderer/[^"]+"' "$file" | sed -E 's/#include "(.*)"/\1/')
    if grep -qE '^#include ["<](io|app)/' "$file"; then
        report "$file includes io/ or app/: the renderer depends on neither"
    fi
    if grep -qE '^#include <(imgui|GLFW|itk|gdcm|nlohmann|CLI|stb)' "$file"; then
        report "$file includes a GUI, ITK, JSON, CLI or stb header: not in renderer/"
    fi
    if [[ $folder != gl ]] && grep -qE '^#include <(epoxy|EGL|GL)/' "$file"; then
        report "$file includes GL: only renderer/gl/ and app/ may"
    fi
done
for file in $(find io -name '*.h' -o -name '*.cpp' | sort); do
    grep -qE '^#include "app/' "$file" && report "$file includes app/: io depends only on the renderer"
done
# The workbench (app/core, app/gui) never builds on the headless commands: what both need lives in
# app/core, which app/cli may include; and app/core holds no GUI.
for file in $(find app/core app/gui -name '*.h' -o -name '*.cpp' | sort); do
    grep -qE '^#include "app/cli/' "$file" &&
        report "$file includes app/cli/: app/core and app/gui may not (move what both need to app/core)"
done
for file in $(find app/core -name '*.h' -o -name '*.cpp' | sort); do
    grep -qE '^#include "app/gui/' "$file" && report "$file includes app/gui/: app/core holds no GUI"
done
exit $bad
