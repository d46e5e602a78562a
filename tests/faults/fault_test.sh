#!/usr/bin/env bash
# Faults while writing: a file-size limit (ulimit -f, which floc meets as EFBIG, the same
# path as a full disk) while writing the movie, PNG frames, a trajectory, and while
# resuming from a checkpoint. Each must stop with exit 1 and one error line naming the file,
# run.json saying "failed", no output under its final name (only .part), and the last good
# checkpoint intact: a resume without the limit then finishes the job. Last, the output
# directory removed, and made unwritable, while a job writes into it.
#   tests/faults/fault_test.sh FLOC_EXE SOURCE_DIR SCRATCH_DIR
set -uo pipefail
floc="$1"; src="$2"; out="$3"
rm -rf "$out"; mkdir -p "$out"
scene="$src/scenes/paper-n200.toml"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# wait_for FILE PID: until FILE exists and is not empty (the job has begun writing it), or
# the job PID ended, or 300 s passed: no fixed sleep, so a busy machine only takes longer.
wait_for() {
  local file="$1" pid="$2" tries=0
  while [ ! -s "$file" ] && kill -0 "$pid" 2>/dev/null && [ "$tries" -lt 6000 ]; do
    sleep 0.05
    tries=$((tries + 1))
  done
}

# expect_write_failure NAME LIMIT_KB FINAL_FILE ARGS...: runs floc ARGS under ulimit -f.
# FINAL_FILE may be a pattern (the PNG writers are a pool: whichever frame meets the limit
# first is the one named).
expect_write_failure() {
  local name="$1" limit="$2" final="$3"; shift 3
  local dir="$out/$name"
  (ulimit -f "$limit"; exec "$floc" "$@" -q -o "$dir") >"$out/$name.out" 2>&1
  local rc=$?
  [ "$rc" = 1 ] || fail "$name: exit $rc, expected 1 ($(cat "$out/$name.out"))"
  [ "$(wc -l <"$out/$name.out")" = 1 ] || fail "$name: not one line: $(cat "$out/$name.out")"
  grep -q "File too large" "$out/$name.out" || fail "$name: the reason is missing: $(cat "$out/$name.out")"
  local named
  named=$(grep -o "$(basename "$final")" "$out/$name.out" | head -1)
  [ -n "$named" ] || fail "$name: the file is not named: $(cat "$out/$name.out")"
  grep -q '"status": "failed"' "$dir/run.json" || fail "$name: run.json does not say failed"
  [ -z "$named" ] || [ ! -e "$dir/$(dirname "$final")/$named" ] \
    || fail "$name: $named exists under its final name"
  echo "ok: $name: $(cat "$out/$name.out")"
}

small=(--set render.width=320 --set render.height=240 --set run.duration=20)
expect_write_failure movie 50 movie.mp4 render "$scene" "${small[@]}" --set render.frames=60
expect_write_failure png 20 'frames/frame_[0-9]*\.png' render "$scene" --set render.width=640 \
  --set render.height=480 --set run.duration=20 --set render.frames=10 --set output.png=true \
  --set 'output.movie=""'
expect_write_failure trajectory 200 t.xyz run "$scene" --set run.duration=200 \
  --set 'output.trajectory="t.xyz"' --set output.trajectory_every=0.01

# The checkpoint survives a failed resume: stop a run (SIGINT: checkpoint), resume it under
# a limit its trajectory outgrows, then resume it without one.
dir="$out/resume"
"$floc" run "$scene" -q -o "$dir" --set run.duration=600 --set 'output.trajectory="t.xyz"' \
  --set output.trajectory_every=0.5 2>"$out/stop.out" &
pid=$!
wait_for "$dir/t.xyz.part" "$pid"
kill -INT "$pid"; wait "$pid"
[ -s "$dir/checkpoint.floc" ] || fail "resume: no checkpoint after SIGINT"
cp "$dir/checkpoint.floc" "$out/checkpoint.before"
size_kb=$(( $(stat -c %s "$dir/t.xyz.part") / 1024 + 64 ))
(ulimit -f "$size_kb"; exec "$floc" run --resume "$dir" -q) >"$out/resume.out" 2>&1
rc=$?
[ "$rc" = 1 ] || fail "resume under the limit: exit $rc ($(cat "$out/resume.out"))"
grep -q "File too large" "$out/resume.out" || fail "resume: $(cat "$out/resume.out")"
cmp -s "$dir/checkpoint.floc" "$out/checkpoint.before" || fail "resume: the checkpoint changed"
[ ! -e "$dir/t.xyz" ] || fail "resume: t.xyz exists under its final name"
"$floc" run --resume "$dir" -q >"$out/resume2.out" 2>&1 || fail "resume without the limit: $(cat "$out/resume2.out")"
[ -s "$dir/t.xyz" ] && [ -s "$dir/efficiency.tsv" ] || fail "resume without the limit: outputs missing"
echo "ok: resume: $(cat "$out/resume.out"); the checkpoint intact, and the job then finished"
# The output directory removed mid-run: exit 1, one line naming a file in it.
dir="$out/removed"
"$floc" run "$scene" -q -o "$dir" --set run.duration=600 --set 'output.trajectory="t.xyz"' \
  --set output.trajectory_every=0.5 >"$out/removed.out" 2>&1 &
pid=$!
wait_for "$dir/t.xyz.part" "$pid"
rm -rf "$dir"
wait "$pid"
rc=$?
[ "$rc" = 1 ] || fail "removed directory: exit $rc ($(cat "$out/removed.out"))"
[ "$(wc -l <"$out/removed.out")" = 1 ] && grep -q "$dir/" "$out/removed.out" \
  || fail "removed directory: $(cat "$out/removed.out")"
echo "ok: removed directory: $(cat "$out/removed.out")"
# The output directory made unwritable mid-run. Root writes through permissions, so the
# directory is made immutable (chattr +i, ext4 and most Linux filesystems): files open in it
# stay writable, nothing can be created or renamed. Exit 1, one line naming a file in it,
# nothing under a final name; writable again, the job resumes from its last checkpoint.
dir="$out/unwritable"
"$floc" run "$scene" -q -o "$dir" --set run.duration=600 --set 'output.trajectory="t.xyz"' \
  --set output.trajectory_every=0.5 --set run.checkpoint_minutes=0.005 >"$out/unwritable.out" 2>&1 &
pid=$!
wait_for "$dir/checkpoint.floc" "$pid"
if chattr +i "$dir" 2>/dev/null; then
  wait "$pid"
  rc=$?
  chattr -i "$dir"
  [ "$rc" = 1 ] || fail "unwritable directory: exit $rc ($(cat "$out/unwritable.out"))"
  [ "$(wc -l <"$out/unwritable.out")" = 1 ] && grep -q "$dir/" "$out/unwritable.out" \
    || fail "unwritable directory: $(cat "$out/unwritable.out")"
  [ ! -e "$dir/t.xyz" ] && [ ! -e "$dir/efficiency.tsv" ] || fail "unwritable directory: a final name"
  "$floc" run --resume "$dir" -q >"$out/unwritable2.out" 2>&1 \
    || fail "unwritable directory, resumed: $(cat "$out/unwritable2.out")"
  [ -s "$dir/t.xyz" ] && [ -s "$dir/efficiency.tsv" ] || fail "unwritable directory: not finished"
  echo "ok: unwritable directory: $(cat "$out/unwritable.out"); resumed to the end"
else
  kill "$pid"; wait "$pid"
  echo "skipped: unwritable directory (chattr +i is not allowed here)"
fi
exit $((failures > 0))
