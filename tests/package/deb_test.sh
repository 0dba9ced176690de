#!/usr/bin/env bash
# ctest `package_deb`: `cpack -G DEB` from the build tree; its Depends name the linked Debian
# libraries (dpkg-shlibdeps), and the unpacked package renders a preset by name.
# METHOD: none (docs/DEVELOPING.md, "Install and package").
# Usage: deb_test.sh CPACK BUILD_DIR GUI GL (1 or 0)
set -euo pipefail
cpack=$1 build=$2 gui=$3 gl=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tmp=$(cd "$tmp" && pwd -P)
fail() { echo "package_deb: $*" >&2; exit 1; }

"$cpack" -G DEB --config "$build/CPackConfig.cmake" -B "$tmp" >"$tmp/cpack.log" 2>&1 ||
    { cat "$tmp/cpack.log" >&2; fail "cpack failed"; }
debs=("$tmp"/focal_*.deb)
[[ -f ${debs[0]} ]] || fail "no focal_*.deb in $tmp: $(ls "$tmp")"
deb=${debs[0]}
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
expected=(libc6 libstdc++6 libtbb libinsighttoolkit)
if [[ $gui == 1 || $gl == 1 ]]; then
    expected+=(libepoxy0 libgl1 libegl1)
fi
if [[ $gui == 1 ]]; then
    expected+=(libglfw3)
fi
for lib in "${expected[@]}"; do
    [[ $depends == *"$lib"* ]] || fail "Depends lacks $lib: $depends"
done
info=$(dpkg-deb -I "$deb")
grep -qF " Depends: $depends" <<<"$info" || fail "dpkg-deb -I lists no Depends: $info"
contents=$(dpkg-deb -c "$deb")
for f in ./usr/bin/focal ./usr/share/focal/presets/liver-dvr.json ./usr/share/doc/focal/README.md; do
    grep -qF " $f" <<<"$contents" || fail "not in the package: $f"
done

dpkg-deb -x "$deb" "$tmp/root"
cd "$tmp/root"
"$tmp/root/usr/bin/focal" render phantom:48x48x24 --preset liver-dvr --size 32x32 \
    --out "$tmp/x.png" --stats "$tmp/x.json"
grep -qF "\"preset\": \"$tmp/root/usr/share/focal/presets/liver-dvr.json\"" "$tmp/x.json" ||
    fail "the packaged focal rendered another preset: $(grep '"preset"' "$tmp/x.json")"
echo "package_deb: ok ($(basename "$deb"), $(stat -c %s "$deb") bytes)"
