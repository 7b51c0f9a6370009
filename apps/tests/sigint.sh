#!/usr/bin/env bash
# Ctrl-C mid-run: SIGINT after a few frames must stop the runner after the current frame with exit
# status 130, leaving a complete .pvd whose every frame reads back (anydim inspect).
set -u
anydim=$1 out=$2
rm -rf "$out"
mkdir -p "$(dirname "$out")"
"$anydim" run toy_ball --frames 100000 --every 1 --out "$out" >"$out.log" 2>&1 &
pid=$!
started=0
for _ in $(seq 1 1200); do # up to 120 s for 3 frames on the collection
  if [ -f "$out/toy_ball.pvd" ] && [ "$(grep -c '<DataSet' "$out/toy_ball.pvd")" -ge 3 ]; then started=1; break; fi
  kill -0 $pid 2>/dev/null || break # the runner ended early
  sleep 0.1
done
if [ $started -ne 1 ]; then
  echo "the runner did not write 3 frames:"; cat "$out.log"; kill -9 $pid 2>/dev/null; exit 1
fi
kill -INT $pid
wait $pid
rc=$?
cat "$out.log" | tail -5
[ $rc -eq 130 ] || { echo "exit status $rc, expected 130"; exit 1; }
grep -q "interrupted after frame" "$out.log" || { echo "no interruption message"; exit 1; }
"$anydim" inspect "$out/toy_ball.pvd" || exit 1
grep -q '"interrupted": 1' "$out/results/toy_ball.json" || { echo "results do not say interrupted"; exit 1; }
