#!/usr/bin/env bash
# An installed floc runs from anywhere: `cmake --install` into a temporary prefix, then
# `floc snapshot` from another directory reads the prefix's shaders, font and scenes (the
# test breaks a shader in the prefix and expects the error to name it), and an experiment
# finds its own scene and the figures' font there. Then
# `cpack -G DEB` makes a package whose Depends lists the runtime libraries.
# Usage: install_test.sh BUILD_DIR
set -euo pipefail
build="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cd "$tmp"  # not the source or build tree
"$tmp/prefix/bin/floc" snapshot "$tmp/prefix/share/floc/scenes/fig2.toml" --at 2 --size 160x120 \
  -o "$tmp/frame.png" >/dev/null
test -s "$tmp/frame.png"
mv "$tmp/prefix/share/floc/shaders/line.vert" "$tmp/line.vert"
if "$tmp/prefix/bin/floc" snapshot "$tmp/prefix/share/floc/scenes/fig2.toml" --at 2 \
  --size 160x120 -o "$tmp/bad.png" 2>"$tmp/err"; then
  echo "FAIL: the installed floc did not read its own shaders" >&2
  exit 1
fi
grep -q "$tmp/prefix/share/floc/shaders" "$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
mv "$tmp/line.vert" "$tmp/prefix/share/floc/shaders/line.vert"
# The installed README's links resolve (docs/ and the demo picture are installed beside it).
doc="$tmp/prefix/share/doc/floc"
for link in $(grep -o '](\([^)#]*\)' "$doc/README.md" | sed 's/^](//' | grep -v '^http' | sort -u); do
  [ -e "$doc/$link" ] || { echo "FAIL: the installed README links to $link, not in $doc" >&2; exit 1; }
done
# Bash completion (commands, options, scene keys after --set) and the man page.
completion="$tmp/prefix/share/bash-completion/completions/floc"
words=$(bash -c 'source "$1"; COMP_WORDS=(floc run x.toml --thr); COMP_CWORD=3; _floc; echo "${COMPREPLY[*]}"' _ "$completion")
[ "$words" = "--threads" ] || { echo "FAIL: completion of 'floc run --thr': '$words'" >&2; exit 1; }
words=$(bash -c 'source "$1"; COMP_WORDS=(floc run x.toml --set model.noi); COMP_CWORD=4; _floc; echo "${COMPREPLY[*]}"' _ "$completion")
[ "$words" = "model.noise= model.noise_convention=" ] || { echo "FAIL: completion of --set model.noi: '$words'" >&2; exit 1; }
words=$(bash -c 'source "$1"; COMP_WORDS=(floc experiment no); COMP_CWORD=2; _floc; echo "${COMPREPLY[*]}"' _ "$completion")
[ "$words" = "noise" ] || { echo "FAIL: completion of 'floc experiment no': '$words'" >&2; exit 1; }
if command -v help2man >/dev/null; then
  grep -q "floc" "$tmp/prefix/share/man/man1/floc.1" || { echo "FAIL: no man page" >&2; exit 1; }
fi
# A shipped scene by name, from a directory without it.
"$tmp/prefix/bin/floc" scene fig2 >/dev/null 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
grep -q "using the shipped scene $tmp/prefix/share/floc/scenes/fig2.toml" "$tmp/err" \
  || { cat "$tmp/err" >&2; exit 1; }
# An experiment without a scene takes its own from the prefix, and draws its figure in the
# prefix's font.
"$tmp/prefix/bin/floc" experiment encounter --quick --d 1 --phi 90 -q -o "$tmp/enc" >/dev/null
grep -q "scene = $tmp/prefix/share/floc/scenes/fig3-encounter.toml" "$tmp/enc/encounter.spec"
test -s "$tmp/enc/fig3-encounter.pdf"
# The Python module: `import floc` from another directory finds the prefix's package, its
# shaders (a frame is drawn) and the prefix's floc for the jobs.
python_site=""
if [[ -d $build/python/floc ]]; then
  python_site=$(ls -d "$tmp"/prefix/lib/python3*/dist-packages)
  (cd "$tmp" && env -u FLOC_EXE -u FLOC_SHADER_DIR -u FLOC_ASSET_DIR -u FLOC_SCENE_DIR \
     PYTHONPATH="$python_site" /usr/bin/python3 -c "
import floc
assert floc.__file__.startswith('$python_site'), floc.__file__
scene = floc.Scene.load('fig2').set('model.agents', 20)
assert scene.file == '$tmp/prefix/share/floc/scenes/fig2.toml', scene.file
image = floc.Renderer(scene, (160, 90)).render(floc.Simulation(scene))
assert image.shape == (90, 160, 4) and image[..., :3].max() > 0
assert floc._floc_exe() == '$tmp/prefix/bin/floc', floc._floc_exe()
") || { echo "FAIL: the installed Python module" >&2; exit 1; }
fi
(cd "$build" && cpack -G DEB -B "$tmp/deb" >/dev/null)
deb=$(ls "$tmp"/deb/*.deb)
depends=$(dpkg-deb -f "$deb" Depends)
for lib in libavcodec libegl1 libhdf5 libegl-mesa0 libgl1-mesa-dri; do
  grep -q "$lib" <<<"$depends" || { echo "FAIL: Depends lacks $lib: $depends" >&2; exit 1; }
done
contents=$(dpkg-deb -c "$deb")
grep -q "usr/share/floc/shaders/line.vert" <<<"$contents"
grep -q "usr/bin/floc" <<<"$contents"
grep -q "usr/share/bash-completion/completions/floc" <<<"$contents"
grep -q "usr/share/doc/floc/docs/commands.md" <<<"$contents"
if command -v help2man >/dev/null; then grep -q "usr/share/man/man1/floc.1" <<<"$contents"; fi
if [[ -n $python_site ]]; then
  grep -qE "usr/lib/python3[.0-9]*/dist-packages/floc/_core.*\.so" <<<"$contents" \
    || { echo "FAIL: the .deb lacks the Python module" >&2; exit 1; }
  grep -q "usr/lib/python3[.0-9]*/dist-packages/floc/__init__.py" <<<"$contents"
fi
echo "install test passed: $(basename "$deb"), Depends: $depends"
