#!/usr/bin/env bash
# ctest `package_install`: `cmake --install` into a temporary prefix, moved afterwards, and the
# installed focal renders `--preset liver-dvr` by name from another folder, with its own presets.
# METHOD: none (docs/DEVELOPING.md, "Install and package").
# Usage: install_test.sh CMAKE BUILD_DIR GUI (1 or 0)
set -euo pipefail
cmake=$1 build=$2 gui=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tmp=$(cd "$tmp" && pwd -P) # the path /proc/self/exe reports
fail() { echo "package_install: $*" >&2; exit 1; }

"$cmake" --install "$build" --prefix "$tmp/staged" >/dev/null
mv "$tmp/staged" "$tmp/prefix" # a moved prefix must still find its presets
prefix=$tmp/prefix
for f in bin/focal share/focal/presets/liver-dvr.json share/focal/presets/README.md \
    share/focal/presets/tf/ct_bone.json share/doc/focal/DEVELOPING.md share/doc/focal/README.md; do
    [[ -f $prefix/$f ]] || fail "not installed: $f"
done
if [[ $gui == 1 ]]; then
    [[ -f $prefix/share/applications/focal.desktop ]] || fail "not installed: focal.desktop"
    [[ -f $prefix/share/icons/hicolor/scalable/apps/focal.svg ]] || fail "not installed: focal.svg"
    if command -v desktop-file-validate >/dev/null; then
        desktop-file-validate "$prefix/share/applications/focal.desktop"
    fi
fi

mkdir "$tmp/elsewhere" && cd "$tmp/elsewhere" # no presets/ here, nor the source tree's
"$prefix/bin/focal" render phantom:48x48x24 --preset liver-dvr --size 32x32 --out "$tmp/x.png" \
    --stats "$tmp/x.json"
[[ -s $tmp/x.png ]] || fail "no image written"
grep -qF "\"preset\": \"$prefix/share/focal/presets/liver-dvr.json\"" "$tmp/x.json" ||
    fail "rendered another preset file than the installed one: $(grep '"preset"' "$tmp/x.json")"

if "$prefix/bin/focal" render phantom:16x16x8 --preset no-such-preset --out "$tmp/y.png" \
    2>"$tmp/err"; then
    fail "an unknown preset name succeeded"
fi
grep -qF "searched $prefix/share/focal/presets;" "$tmp/err" || fail "searched folders: $(cat "$tmp/err")"
grep -qF "liver-dvr" "$tmp/err" || fail "available names: $(cat "$tmp/err")"
echo "package_install: ok ($prefix)"
