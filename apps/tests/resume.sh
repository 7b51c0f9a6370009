#!/usr/bin/env bash
# Checkpoint / resume: toy_ball run 30 frames straight (A), 12 frames with --checkpoint-every 12 then
# --resume to 30 (B), and 30 frames with --checkpoint-every 12 resumed from frame 12 into its own
# output (C: the frames it wrote after 12 are dropped from the .pvd and written again). The results
# that depend on the state (state_hash: a hash of the final DOFs' and velocities' bits; final_energy,
# time, frames, Newton iterations and contact pairs per frame, connection gap) must be equal as
# text, the .pvd collections identical and every VTU frame byte-identical. A checkpoint of another
# scene, a truncated checkpoint and one past the run's frame count are errors (exit 2).
set -u
anydim=$1 out=$2
rm -rf "$out"
mkdir -p "$out"
run() { # dir, args...: runs, stops the test on a non-zero exit
  local d=$1; shift
  "$anydim" run toy_ball --every 5 --out "$out/$d" "$@" >>"$out/$d.log" 2>&1 || {
    echo "anydim run $* failed:"; tail -5 "$out/$d.log"; exit 1; }
}
run A --frames 30
run B --frames 12 --checkpoint-every 12
[ -f "$out/B/checkpoints/toy_ball_00012.ckpt" ] || { echo "no checkpoint B/checkpoints/toy_ball_00012.ckpt"; exit 1; }
run B --frames 30 --resume "$out/B/checkpoints/toy_ball_00012.ckpt"
grep -q "resumed from .* at frame 12" "$out/B.log" || { echo "no resume message"; exit 1; }
run C --frames 30 --checkpoint-every 12
[ -f "$out/C/checkpoints/toy_ball_00024.ckpt" ] || { echo "no checkpoint C/checkpoints/toy_ball_00024.ckpt"; exit 1; }
run C --frames 30 --resume "$out/C/checkpoints/toy_ball_00012.ckpt"
ls "$out"/C/checkpoints/*.tmp >/dev/null 2>&1 && { echo "a temporary checkpoint file was left"; exit 1; }

keys='"(frames|state_hash|final_energy|time|newton_per_frame|contact_pairs_per_frame|max_connection_gap)"'
grep -E "$keys" "$out/A/results/toy_ball.json" >"$out/A.keys"
[ "$(wc -l <"$out/A.keys")" -eq 7 ] || { echo "results lack keys:"; cat "$out/A.keys"; exit 1; }
grep -q '"frames": 30' "$out/A.keys" || { echo "A did not run 30 frames"; exit 1; }
for d in B C; do
  grep -E "$keys" "$out/$d/results/toy_ball.json" >"$out/$d.keys"
  diff "$out/A.keys" "$out/$d.keys" || { echo "results of $d differ from the straight run's"; exit 1; }
  diff "$out/A/toy_ball.pvd" "$out/$d/toy_ball.pvd" || { echo "$d's collection differs"; exit 1; }
  for f in "$out"/A/toy_ball/*.vtu; do
    cmp "$f" "$out/$d/toy_ball/$(basename "$f")" || { echo "$d's frame $(basename "$f") differs"; exit 1; }
  done
  "$anydim" inspect "$out/$d/toy_ball.pvd" || exit 1
done
echo "state: $(grep state_hash "$out/A.keys")"

expect_error() { # message regex, args...
  local re=$1; shift
  "$anydim" run "$@" --out "$out/E" >"$out/E.log" 2>&1
  local rc=$?
  [ $rc -eq 2 ] || { echo "anydim run $*: exit $rc, expected 2"; cat "$out/E.log"; exit 1; }
  grep -Eq "$re" "$out/E.log" || { echo "anydim run $*: no message matching $re"; cat "$out/E.log"; exit 1; }
}
expect_error 'is of scene "toy_ball"' toy_tunnel --frames 20 --resume "$out/B/checkpoints/toy_ball_00012.ckpt"
head -c 300 "$out/B/checkpoints/toy_ball_00012.ckpt" >"$out/truncated.ckpt"
expect_error 'truncated' toy_ball --frames 20 --resume "$out/truncated.ckpt"
expect_error 'past the run' toy_ball --frames 10 --resume "$out/B/checkpoints/toy_ball_00012.ckpt"
echo "resume: bitwise equal, errors named"
