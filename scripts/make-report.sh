#!/usr/bin/env bash
# Regenerates docs/RESULTS.md and its figures under docs/img/ in one run:
# installs ViSP (libvisp-dev, visp-images-data) when missing, builds, then runs
#   invjac-track on every bundled dataset, invjac-bench (convergence
#   frequency and speed against ECC and LK-Ceres), invjac-track on ViSP's real
#   mire-2 sequence (default and --refine, ECC as the reference, overlay
#   montage), and the side-by-side comparison invjac-compare-visp (tracking
#   with ViSP's template trackers, convergence frequency, servoing against
#   vpServo and ViSP's photometric servoing, convergence-domain study).
# Without ViSP (NO_VISP=1, or when it cannot be installed) the comparison
# sections say so and invjac-servo's own runs and study stand in.
#   OUT=DIR             raw outputs (default out/report; docs/ gets the figures)
#   BUILD_DIR=DIR       build directory (default build)
#   JOBS=N              build jobs (default 2)
#   STUDY_TRIALS=N      convergence-domain trials per level (default 10)
#   STUDY_ITERATIONS=N  iterations per study trial (default 200)
#   CONV_TRIALS=N       convergence-frequency trials per sigma (default 100)
#   FRAMES=N            frames per sequence in the comparison (default 0: all)
#   REPORT_ONLY=1       rewrite RESULTS.md and docs/img from the outputs already in OUT (no runs)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
work=${OUT:-$root/out/report}
jobs=${JOBS:-2}
study_trials=${STUDY_TRIALS:-10}
study_iterations=${STUDY_ITERATIONS:-200}
conv_trials=${CONV_TRIALS:-100}
frames=${FRAMES:-0}
report_only=${REPORT_ONLY:-0}
img=$root/docs/img
results=$root/docs/RESULTS.md
mire_dir=/usr/share/visp-images-data/ViSP-images/mire-2
mire_init=70,170,235,165,240,265,75,272  # corners inside the black face of the target, chosen on frame 0 by eye
cube_dir=/usr/share/visp-images-data/ViSP-images/cube
cube_init=260,20,370,20,370,125,260,125  # part of the comic poster the cube stands on (planar), beside the cube, by eye
cd "$root"

start=$(date +%s)
started_utc=$(date -u +%Y-%m-%dT%H:%M:%SZ)

# ---- dependencies and build -------------------------------------------------
if [ "${NO_VISP:-0}" = 1 ]; then
  "$root/scripts/install-deps.sh" jq
elif ! "$root/scripts/install-deps.sh" jq libvisp-dev visp-images-data; then
  echo "make-report: ViSP could not be installed; the comparison sections will be skipped" >&2
  "$root/scripts/install-deps.sh" jq
fi
visp_flag=ON
[ "${NO_VISP:-0}" = 1 ] && visp_flag=OFF
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} -DINVJAC_WITH_VISP=$visp_flag >/dev/null
targets=$(cmake --build "$build" --target help)
want=(invjac-track invjac-servo)
have_bench=0; have_visp=0
grep -q invjac-bench <<<"$targets" && { want+=(invjac-bench); have_bench=1; }
grep -q invjac-learn-servo <<<"$targets" && want+=(invjac-learn-servo)
grep -q invjac-compare-visp <<<"$targets" && { want+=(invjac-compare-visp invjac-compare-montage); have_visp=1; }
echo "make-report: building ${want[*]} (-j $jobs)" >&2
cmake --build "$build" --target "${want[@]}" -j "$jobs" >/dev/null
track=$build/apps/invjac-track
servo=$build/apps/invjac-servo
bench=$build/bench/invjac-bench
compare=$build/compare/invjac-compare-visp
montage=$build/compare/invjac-compare-montage
have_mire=0
[ -f "$mire_dir/image.0001.pgm" ] && have_mire=1

[ "$report_only" = 1 ] || rm -rf "$work"
rm -rf "$img"
mkdir -p "$work" "$img"
cmdlog=$work/commands.txt
[ "$report_only" = 1 ] || : >"$cmdlog"
# Runs a command, recording it (paths relative to the repository) for the report.
run() {
  local shown="$*"
  shown=${shown//$build/BUILD}
  shown=${shown//$work/OUT}
  shown=${shown//$root\//}
  echo "$shown" >>"$cmdlog"
  echo "make-report: $shown" >&2
  "$@"
}
json_tail() { sed -n '/^{/,$p'; }  # the --json summary printed last on stdout
max_frame() { awk 'NR == 1 || $2 > m { m = $2; f = $1 } END { print f }'; }  # frame of the largest distance
put_img() { mkdir -p "$(dirname "$2")" && cp "$1" "$2"; }

datasets=()
heldout=()
for d in datasets/heldout/*/; do [ -d "$d/frames" ] && heldout+=("$(basename "$d")"); done
for d in datasets/*/; do [ -d "$d/frames" ] && datasets+=("$(basename "$d")"); done
scenarios=(paper-rot50 paper-rot160 paper-rot180 paper-complex)

# RMS corner distance per frame between two track files (frame-aligned rows);
# prints "frame distance" lines.
track_distance() {
  awk -F, 'NR == FNR { if (FNR > 1) for (i = 2; i <= 9; ++i) ref[$1, i] = $i; next }
           FNR > 1 && $2 != "" { s = 0; for (k = 2; k <= 9; k += 2) s += ($k - ref[$1, k])^2 + ($(k+1) - ref[$1, k+1])^2;
                                  printf "%d %.3f\n", $1, sqrt(s / 4) }' "$1" "$2"
}

# ---- runs ---------------------------------------------------------------------
if [ "$report_only" = 0 ]; then
mkdir -p "$work/track"
for n in "${datasets[@]}"; do
  run "$track" --input "datasets/$n" --gt "datasets/$n/groundtruth.csv" --output "$work/track/$n.csv" \
    --overlay "$work/track/$n-overlay" --json --quiet >"$work/track/$n.txt"
  json_tail <"$work/track/$n.txt" >"$work/track/$n.json"
done
if [ $have_bench = 1 ]; then
  run "$bench" --convergence --trials "$conv_trials" --csv "$work/bench-convergence.csv" --quiet >"$work/bench-convergence.txt"
  run "$bench" --input datasets/slow --quiet >"$work/bench-speed.txt"
  # Every method on every sequence: bundled, held-out (ray cast, never tuned
  # on) and real footage (ECC's track as the reference): errors, silent
  # failures, lost frames, time.
  eval_inputs=$(printf 'datasets/%s,' "${datasets[@]}")$(printf 'datasets/heldout/%s,' "${heldout[@]}")
  real_args=()
  [ $have_mire = 1 ] && real_args+=(--real "$mire_dir/image.%04d.pgm" --real-init "$mire_init" --real-name mire-2)
  [ -f "$cube_dir/image.0000.pgm" ] && real_args+=(--real "$cube_dir/image.%04d.pgm" --real-init "$cube_init" --real-name cube)
  run "$bench" --input "${eval_inputs%,}" "${real_args[@]}" --quiet --json >"$work/bench-eval.txt"
  json_tail <"$work/bench-eval.txt" >"$work/bench-eval.json"  # Real hand-held video scored as its benchmark scores (POT-210's V25_2
  # excerpt, annotated by hand): every method of the build, the precision plot.
  run "$bench" --pot datasets/real/pot-V25_2 --plot "$work/pot-precision.png" --json --quiet >"$work/bench-pot.txt"
  json_tail <"$work/bench-pot.txt" >"$work/bench-pot.json"
fi
if [ $have_mire = 1 ]; then
  # Real footage: ECC (the most accurate tracker on the synthetic sets) is the
  # reference the invjac runs are measured against (no ground truth exists).
  m=$work/mire-2
  mkdir -p "$m"
  run "$track" --input "$mire_dir/image.%04d.pgm" --init "$mire_init" --method ecc --output "$m/ecc.csv" \
    --json --quiet >"$m/ecc.txt"
  run "$track" --input "$mire_dir/image.%04d.pgm" --init "$mire_init" --gt "$m/ecc.csv" --output "$m/invjac.csv" \
    --overlay "$m/invjac-overlay" --json --quiet >"$m/invjac.txt"
  run "$track" --input "$mire_dir/image.%04d.pgm" --init "$mire_init" --refine --gt "$m/ecc.csv" \
    --output "$m/invjac-refine.csv" --overlay "$m/invjac-refine-overlay" --json --quiet >"$m/invjac-refine.txt"
  for k in ecc invjac invjac-refine; do json_tail <"$m/$k.txt" >"$m/$k.json"; done
fi
if [ $have_visp = 1 ]; then
  [ ${#heldout[@]} -gt 0 ] && run "$compare" --out "$work/visp-heldout" --datasets datasets/heldout --sections track --no-real \
    --frames "$frames" --quiet >"$work/visp-heldout.txt"
  run "$compare" --out "$work/visp" --datasets datasets --trials "$conv_trials" --study-trials "$study_trials" \
    --study-iterations "$study_iterations" --frames "$frames" --no-cache --quiet >"$work/visp.txt"
else
  for s in "${scenarios[@]}"; do
    run "$servo" --scenario "$s" --method all --out "$work/servo/$s" --no-cache --quiet >"$work/servo-$s.txt"
  done
  run "$servo" --study --scenario paper-rot50 --method all --trials "$study_trials" --study-iterations "$study_iterations" \
    --out "$work/study" --quiet >"$work/study.txt"
fi
# Held-out scenes (datasets/servo-heldout): the study with depth-relative
# levels for invjac's laws and, with ViSP, ViSP's photometric law too; the
# learning time of the default cascade before/after (invjac-learn-servo).
heldout_methods=jplus-intensity,photometric,jplus-points,ibvs-current,ibvs-desired,ibvs-mean
mkdir -p "$work/heldout"
for f in datasets/servo-heldout/*.json; do
  h=$(basename "$f" .json)
  if [ $have_visp = 1 ]; then
    run "$compare" --sections study --study-scenario "$f" --study-translation-rel --study-trials "$study_trials" \
      --study-iterations "$study_iterations" --study-methods "$heldout_methods,visp-photometric" \
      --out "$work/heldout/$h" --no-cache --quiet >"$work/heldout/$h.txt"
    jq '.servo.study' "$work/heldout/$h/compare.json" >"$work/heldout/$h/study.json"
  else
    run "$servo" --study --scenario "$f" --method "$heldout_methods" --translation-rel --trials "$study_trials" \
      --study-iterations "$study_iterations" --out "$work/heldout/$h" --no-cache --quiet >"$work/heldout/$h.txt"
  fi
done
[ -x "$build/bench/invjac-learn-servo" ] &&
  run "$build/bench/invjac-learn-servo" --json "$work/learn-servo.json" >"$work/learn-servo.txt"
echo "$(( $(date +%s) - start )) $started_utc" >"$work/run.txt"
fi  # report_only
read -r run_seconds started_utc <"$work/run.txt"

# ---- figures ------------------------------------------------------------------
if [ $have_visp = 1 ]; then
  for f in "$work"/visp/img/*.png; do put_img "$f" "$img/$(basename "$f")"; done
else
  for n in "${datasets[@]}"; do
    for k in 0050 0099; do
      [ -f "$work/track/$n-overlay/$k.png" ] && put_img "$work/track/$n-overlay/$k.png" "$img/invjac_track_${n}_$k.png"
    done
  done
  for s in "${scenarios[@]}"; do
    for mth in $(jq -r '.methods | keys_unsorted[]' "$work/servo/$s/summary.json"); do
      put_img "$work/servo/$s/$mth/image_trajectories.png" "$img/servo_${s}_${mth}_trajectories.png"
      put_img "$work/servo/$s/$mth/errors.png" "$img/servo_${s}_${mth}_errors.png"
    done
  done
  for f in success_tilt success_roll; do
    [ -f "$work/study/$f.png" ] && put_img "$work/study/$f.png" "$img/study_${f#success_}.png"
  done
fi
[ -f "$work/pot-precision.png" ] && put_img "$work/pot-precision.png" "$img/pot_precision.png"
mire_frames=""
if [ $have_mire = 1 ]; then
  m=$work/mire-2
  track_distance "$m/ecc.csv" "$m/invjac.csv" >"$m/invjac-vs-ecc.txt"
  track_distance "$m/ecc.csv" "$m/invjac-refine.csv" >"$m/invjac-refine-vs-ecc.txt"
  worst=$(max_frame <"$m/invjac-vs-ecc.txt")
  # Frame numbers follow the files (image.0001.pgm is frame 1), as the overlay's do.
  first=$(awk -F, 'NR == 2 { print $1 }' "$m/invjac.csv")
  last=$((first + $(jq .frames "$m/invjac.json") - 1))
  span=$((last - first))
  mire_frames=$(printf '%s\n' "$first" $((first + span / 4)) "$worst" $((first + span / 2)) $((first + 3 * span / 4)) "$last" |
    sort -n -u | paste -sd,)
  if [ -x "$montage" ]; then
    "$montage" --dir "$m/invjac-overlay" --label default --dir "$m/invjac-refine-overlay" --label "--refine" \
      --frames "$mire_frames" --panel-width 160 --out "$img/invjac_track_mire-2.png" \
      --title "invjac-track on mire-2, green: invjac, blue: ECC reference (top: defaults; bottom: --refine)"
  fi
fi

# ---- RESULTS.md ---------------------------------------------------------------
J='def num: if . == null then "–" else . end;
   def r(n): if . == null then "–" else (. * pow(10; n) | round / pow(10; n) | tostring) end;
   def absv: if . < 0 then -. else . end;
   def sci: (absv | log10 | floor) as $e | (. / pow(10; $e) * 10 | round / 10) as $m
            | if ($m | absv) >= 10 then "\($m / 10)e\($e + 1)" else "\($m)e\($e)" end;
   def g: if . == null then "–" elif . == 0 then "0" elif (absv < 0.01) then sci
          elif (absv < 1) then r(4) else r(3) end;
   def pct: if . == null then "–" else (. * 100 | round | tostring) + " %" end;
   def yn: if . then "yes" else "no" end;
   def fl: if . == null or . < 0 then "–" else . end;
   def mean: if length == 0 then null else add / length end;'

# Every method on every sequence (invjac-bench): bundled, held-out, real.
# Real hand-held video, scored as POT-210 scores (invjac-bench --pot).
pot_section() {
  local e=$work/bench-pot.json
  echo "## Real hand-held video: POT-210 V25_2, scored as the benchmark scores (invjac-bench --pot)"
  echo
  echo "The bundled excerpt of POT-210's V25_2 (\`datasets/real/pot-V25_2\`: 1280 x 720, in-plane rotation,"
  echo "corners annotated by hand on every other frame), every method from frame 1's annotation. P@5 / P@15: share"
  echo "of the scored frames within 5 / 15 px (RMS corner error e_AL; lost frames fail); mean e_AL over the frames"
  echo "reported ok; silent: reported ok while more than $(jq .silent_failure_px "$e") px off; ms/frame: median, tracking alone."
  echo
  echo "| method | scored | P@5 | P@15 | mean e_AL (px) | lost | silent | ms/frame |"
  echo "|---|---|---|---|---|---|---|---|"
  jq -r "$J"'.sequences[] | .methods | to_entries[] | "| \(.key) | \(.value.scored) | \(.value.p5 | r(2)) | \(.value.p15 | r(2)) | \(.value.mean_px | r(2)) | \(.value.lost) | \(.value.silent) | \(.value.ms_per_frame_median | g) |"' "$e"
  echo
  echo "ms/frame includes what decoding each frame between the tracker's calls costs it (its code and data leave the"
  echo "caches); the tracker alone, and how much these times move on shared cores: \`docs/tracker.md\`, \"Time\"."
  echo
  echo "![POT V25_2 precision plot](img/pot_precision.png)"
  echo
}

eval_section() {
  local e=$work/bench-eval.json
  echo "## Tracking: every method on every sequence, silent failures counted (invjac-bench)"
  echo
  echo "One run of \`invjac-bench\` (command above) over the bundled datasets, the held-out sequences of"
  echo "\`datasets/heldout/\` (ray cast by a second renderer, never tuned on; \`datasets/README.md\`) and real footage"
  echo "from ViSP's data (no ground truth: ECC's own track is the reference, so ECC has no error there)."
  echo "**Silent failures**: frames reported \`ok\` while more than $(jq .silent_failure_px "$e") px (RMS corner error) from"
  echo "the reference; lost frames count in the errors with the corners they report. ms/frame: median, tracking alone."
  echo
  echo "| sequence | reference | method | error mean / median / max (px) | silent failures | lost | ms/frame | learn (ms) |"
  echo "|---|---|---|---|---|---|---|---|"
  jq -r "$J"'.sequences | to_entries[] | .key as $s | .value.reference as $ref | .value.methods | to_entries[]
    | (($ref == "ecc") and (.key == "ecc")) as $isref
    | if .value.error then "| \($s) | \($ref) | \(.key) | refused: \(.value.error) | – | – | – | – |" else
      "| \($s) | \($ref) | \(.key) | \(if $isref then "reference" else "\(.value.corner_error_mean_px | r(2)) / \(.value.corner_error_median_px | r(2)) / \(.value.corner_error_max_px | r(1))" end) | \(if $isref then "–" else .value.silent_failures end) | \(.value.lost_frames) | \(.value.ms_per_frame_median | g) | \(.value.learn_ms | r(0)) |" end' "$e"
  echo
  jq -r '.sequences as $q | ($q | to_entries | map(.value.methods | to_entries[] | select(.value.silent_failures != null)) | group_by(.key)
    | map("\(.[0].key) \(map(.value.silent_failures) | add)") | join(", ")) as $tot
    | "Silent failures summed over the sequences: " + $tot + "."' "$e"
  echo
  if [ -f "$work/visp-heldout/compare.json" ]; then
    echo "ViSP's template trackers on the held-out sequences (invjac-compare-visp, same loop and loss test):"
    echo
    echo "| sequence | method | error mean / median / max (px) | silent failures | lost | ms/frame (mean) |"
    echo "|---|---|---|---|---|---|"
    jq -r "$J"'.tracking.sequences | to_entries[] | .key as $s | .value | to_entries[]
      | if .value.error then "| \($s) | \(.key) | refused: \(.value.error) | – | – | – |" else
      "| \($s) | \(.key) | \(.value.corner_error_mean_px | r(2)) / \(.value.corner_error_median_px | r(2)) / \(.value.corner_error_max_px | r(1)) | \(.value.silent_failures) | \(.value.lost_frames) | \(.value.ms_per_frame_mean | g) |" end' \
      "$work/visp-heldout/compare.json"
    echo
  fi
}

# Held-out servo scenes: success rate per level and method, and the failures by outcome.
heldout_section() {
  echo "## Held-out servo scenes (datasets/servo-heldout)"
  echo
  echo "Scenes nobody tuned on (textures, depths 0.3-3 m, a 30° desired tilt, fields of view 20-90°; see"
  echo "datasets/servo-heldout/README.md). Depth-relative study levels (translations in units of Z*, equal to the"
  echo "default levels at 3 m), $study_trials trials per level, $study_iterations iterations, the same starts for every method."
  echo "Cells: success rate, then the failures by outcome (study.csv has one row per trial): **stall** = stopped"
  echo "within 5 % of Z* and 5° of the goal, **lost** = under a quarter of the goal's image coverage left,"
  echo "**behind** = the target went behind the camera, **div.** = diverged or ended farther than it started,"
  echo "**far** = stopped (no motion or out of iterations) farther from the goal."
  for f in "$work"/heldout/*/study.json; do
    [ -f "$f" ] || continue
    local h
    h=$(basename "$(dirname "$f")")
    echo
    echo "### $h (Z* = $(jq -r .depth_m "$f") m)"
    if [ "$(jq '.roll_symmetry_deg // [] | length' "$f")" != 0 ]; then
      echo
      echo "The goal view repeats after rolls of $(jq -r '.roll_symmetry_deg | map(tostring + "°") | join(", ")' "$f"): no intensity law can tell those rolls from the goal."
    fi
    echo
    echo "| level | $(jq -r '.methods | join(" | ")' "$f") |"
    echo "|---|$(jq -r '.methods | map("---") | join("|")' "$f")|"
    jq -r "$J"'def why: to_entries | map(select(.key != "converged"))
                 | map("\(.value) \({"stall_near_goal": "stall", "target_lost": "lost", "behind_camera": "behind",
                                     "diverged": "div.", "stall_far": "far"}[.key] // .key)")
                 | if length == 0 then "" else " (" + join(", ") + ")" end;
               . as $st | $st.levels[] | . as $l
               | "| \($l.label) | \($st.methods | map(($l.success_rate[.] | pct) + (($l.outcomes[.] // {}) | why)) | join(" | ")) |"' "$f"
  done
  if [ -f "$work/learn-servo.json" ]; then
    echo
    echo "Learning the default jplus-intensity cascade (invjac-learn-servo, paper-rot50, no cache, one process):"
    echo "$(jq -r "$J"'"before (full views, SVD) \(.learn_ms_before | r(0)) ms, after (point sampler, single-precision normal equations) \(.learn_ms_after | r(0)) ms, ratio \(.ratio | r(1))x"' "$work/learn-servo.json")."
  fi
  echo
}

mire_section() {
  local m=$work/mire-2
  echo "## Real footage: ViSP's mire-2 sequence (invjac-track)"
  echo
  echo "\`$mire_dir/image.%04d.pgm\`: $(jq .frames "$m/invjac.json") frames, 384x288, a hand-held planar target (black face with"
  echo "five white discs on a box) filmed by a moving camera. Initial corners chosen by eye on frame 0, inside the black"
  echo "face: \`$mire_init\` (TL, TR, BR, BL). There is no ground truth: the reference is OpenCV's ECC"
  echo "(\`invjac-track --method ecc\`), and every ViSP tracker agrees with it within about a pixel on every frame"
  echo "(table of the ViSP comparison below), so a distance of more than 5 px from it means the tracker is off the target."
  echo
  echo "| run | lost frames | frames over 5 px from ECC | worst frame | mean / median distance to ECC (px) | learn (ms) | ms/frame (mean) |"
  echo "|---|---|---|---|---|---|---|"
  for k in invjac invjac-refine ecc; do
    local label=$k over="–" worst="–"
    [ "$k" = invjac ] && label="invjac (defaults)"
    [ "$k" = invjac-refine ] && label="invjac --refine"
    [ "$k" = ecc ] && label="ecc (reference)"
    if [ -f "$m/$k-vs-ecc.txt" ]; then
      over=$(awk '$2 >= 5' "$m/$k-vs-ecc.txt" | wc -l)
      worst=$(awk 'NR == 1 || $2 > m { m = $2; f = $1 } END { printf "%d (%.1f px)", f, m }' "$m/$k-vs-ecc.txt")
    fi
    jq -r --arg l "$label" --arg over "$over" --arg worst "$worst" "$J"'"| \($l) | \(.lost_frames) | \($over) | \($worst) | \(if .corner_error_mean_px then "\(.corner_error_mean_px | r(2)) / \(.corner_error_median_px | r(2))" else "–" end) | \(.learn_ms | r(0)) | \(.ms_per_frame_mean | r(3)) |"' "$m/$k.json"
  done
  echo
  # Frames over 5 px from ECC, as ranges.
  local ranges worst
  worst=$(max_frame <"$m/invjac-vs-ecc.txt")
  ranges=$(awk '$2 >= 5 { if (s == "" || $1 != p + 1) { if (s != "") out = out (out == "" ? "" : ", ") (s == p ? s : s "–" p); s = $1 } p = $1 }
                END { if (s != "") out = out (out == "" ? "" : ", ") (s == p ? s : s "–" p); print out }' "$m/invjac-vs-ecc.txt")
  if [ -n "$ranges" ]; then
    echo "**What the overlays show.** With its defaults invjac follows the target from frame 0 to the last frame,"
    echo "but it is more than 5 px from ECC on frames $ranges (worst: frame $worst, in the montage below,"
    # Of those frames, the ones reported ok: the silent failures.
    local silent
    silent=$(awk -F, 'NR == FNR { if ($2 >= 5) far[$1] = 1; next } FNR > 1 && ($1 in far) && $10 == "ok"' \
      FS=' ' "$m/invjac-vs-ecc.txt" FS=',' "$m/invjac.csv" | wc -l)
    echo "green invjac against blue ECC); $silent of them reported \`ok\` (silent failures), the others reported lost"
    echo "($(jq .lost_frames "$m/invjac.json") lost frames in all)."
    echo "The largest inter-frame motion of ECC's corners on this sequence is $(awk -F, 'NR > 2 && $2 != "" { s = 0; for (k = 2; k <= 9; ++k) s += ($k - p[k])^2; d = sqrt(s / 4); if (d > mx) mx = d } $2 != "" { for (k = 2; k <= 9; ++k) p[k] = $k } END { printf "%.1f", mx }' "$m/ecc.csv") px RMS per frame,"
    echo "against a mean of $(jq -r '.corner_motion_px.mean | . * 10 | round / 10' datasets/very-fast/meta.json 2>/dev/null || echo "?") px on \`datasets/very-fast\`, which invjac holds, so this is not a speed"
    echo "limit: the template's black face carries little texture (most of the 20x20 grid samples see flat black and only the"
    echo "disc edges constrain the warp), so the learned predictor is less precise there. With \`--refine\` (Ceres photometric refinement after"
    echo "the cascade) $(awk '$2 >= 5' "$m/invjac-refine-vs-ecc.txt" | wc -l) frames are over 5 px from ECC, at $(jq -r "$J"'.ms_per_frame_mean | r(2)' "$m/invjac-refine.json") ms per frame instead of"
    echo "$(jq -r "$J"'.ms_per_frame_mean | r(2)' "$m/invjac.json") (mean, tracking alone)."
  else
    echo "**What the overlays show.** invjac stays on the target on every frame (within 5 px of ECC)."
  fi
  echo
  [ -f "$img/invjac_track_mire-2.png" ] && { echo "![invjac-track on mire-2](img/invjac_track_mire-2.png)"; echo; }
}

visp_section() {
  local c=$1
  echo "## Comparison with ViSP $(jq -r .visp_version "$c") (invjac-compare-visp, one process)"
  echo
  echo "All methods run in the same program on the same frames, scenes and initial states; run time $(jq '.seconds | round' "$c") s."
  echo
  echo "- **Tracking.** invjac: the hyperplane tracker with invjac-track's defaults (learned on frame 0). ViSP:"
  echo "  vpTemplateTrackerSSDInverseCompositional (visp-ssd-ic), vpTemplateTrackerSSDESM (visp-ssd-esm) and"
  echo "  vpTemplateTrackerZNCCInverseCompositional (visp-zncc-ic) configured as ViSP's template-tracker tutorial:"
  echo "  reference zone = two triangles (TL,TR,BR), (TL,BR,BL) from the initial corners, setSampling(2,2),"
  echo "  setLambda(0.001), setIterationMax(200), setPyramidal(2,1). Warp: vpTemplateTrackerWarpHomography;"
  echo "  ESM refuses that warp (not \"ESM compatible\"), so visp-ssd-esm uses vpTemplateTrackerWarpHomographySL3,"
  echo "  the same 8-DOF homography in SL(3) coordinates. invjac's own baselines (\`ecc\`: OpenCV findTransformECC,"
  echo "  3-level pyramid; \`lk-ceres\`: Lucas-Kanade on Ceres) run in the same process. Every method goes through"
  echo "  invjac's tracking loop and the same loss test (robust NCC of a 400-point grid with the frame-0 template); a"
  echo "  lost frame restarts from the last good estimate; ViSP's tracker is then rebuilt from frame 0 (initFromZone),"
  echo "  because a diverged ViSP alignment leaves state behind that spoils later ones (on very-fast, visp-ssd-ic"
  echo "  loses 98 frames without the rebuild, about half with it). ms/frame is the whole track() call, loss test and"
  echo "  rebuild included (so a ViSP tracker's mean is inflated on sequences it loses: see the median);"
  echo "  init is the learning (invjac) or template preparation (others) on frame 0. In the convergence experiment"
  echo "  ViSP's tracker is rebuilt (untimed) after every failed trial, so trials are independent."
  echo "- **Servoing.** invjac's laws (invjac-servo's methods, J⊕ learned in this run, no cache) and ViSP's: vpServo"
  echo "  (EYEINHAND_CAMERA, PSEUDO_INVERSE, gain = the scenario's lambda) on the 4 corners as vpFeaturePoint with"
  echo "  vpServo::CURRENT / DESIRED / MEAN interaction matrices, and photometric servoing on vpFeatureLuminance"
  echo "  with the Levenberg-Marquardt-like law of ViSP's photometricVisualServoing example (L and H = LᵀL at"
  echo "  the desired image, mu = 0.01 then 0.0001 after 90 iterations, lambda = 30 over its 40 ms sampling"
  echo "  time: twist = -1.2 (H + mu diag H)⁻¹ Lᵀ (I - I*)), on full-resolution views. All run in invjac's servo"
  echo "  loop on views rendered by invjac's ViewRenderer, so every method sees identical images."
  echo
  echo "### Tracking on the bundled datasets"
  echo
  echo "| sequence | method | lost | first lost | error mean (px) | error median (px) | under 5 px | init (ms) | ms/frame mean | ms/frame median |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  jq -r "$J"'.tracking.methods as $ms | .tracking.sequences | to_entries[] | .key as $s | .value as $v | $ms[] | {key: ., value: $v[.]} | "| \($s) | \(.key) | \(.value.lost_frames) | \(.value.first_lost_frame | fl) | \(.value.corner_error_mean_px | r(2)) | \(.value.corner_error_median_px | r(2)) | \(.value.share_under_5px | pct) | \(.value.learn_ms | r(0)) | \(.value.ms_per_frame_mean | r(2)) | \(.value.ms_per_frame_median | r(2)) |"' "$c"
  echo
  echo "Overlays (frames 0, 50 and 99; one row per tracker; white: ground truth):"
  echo
  for n in $(jq -r '.tracking.sequences | keys[]' "$c"); do echo "![tracking $n](img/track_$n.png)"; echo; done
  if jq -e '.tracking.real' "$c" >/dev/null; then
    echo "### Real sequence: ViSP's mire-2 (no ground truth)"
    echo
    echo "$(jq -r '.tracking.real.methods.invjac.frames' "$c") frames of \`ViSP-images/mire-2\`, the same initial corners as above. Agreement: corner RMS"
    echo "distance to $(jq -r .tracking.real.agreement_reference "$c")'s corners on frames both report tracked; \"ok but over 5 px\" counts frames a"
    echo "method reports tracked while it is more than 5 px from the reference."
    echo
    echo "| method | lost | ms/frame | agreement mean (px) | agreement median (px) | agreement max (px) | under 5 px | ok but over 5 px |"
    echo "|---|---|---|---|---|---|---|---|"
    jq -r "$J"'.tracking.methods as $ms | .tracking.real.methods as $v | $ms[] | {key: ., value: $v[.]} | "| \(.key) | \(.value.lost_frames) | \(.value.ms_per_frame_mean | r(2)) | \(.value.agreement_mean_px | r(2)) | \(.value.agreement_median_px | r(2)) | \(.value.agreement_max_px | r(1)) | \(.value.agreement_share_under_5px | pct) | \(.value.ok_but_over_5px | num) |"' "$c"
    echo
    echo "Frames $(jq -r '.tracking.real.overlay_frames | map(tostring) | join(", ")' "$c") (the middle one is where a tracker is farthest from the reference):"
    echo
    echo "![tracking mire-2](img/track_mire-2.png)"
    echo
  fi
  if jq -e '.tracking.convergence' "$c" >/dev/null; then
    echo "### Convergence frequency"
    echo
    echo "Template: frame 0 of \`datasets/$(jq -r .tracking.convergence.dataset "$c")\` at its ground-truth corners. Each trial perturbs every corner"
    echo "coordinate by Gaussian noise of sigma px (redrawn until the quadrilateral is convex), every method aligns"
    echo "once from there on the same frame (invjac: one cascade pass; the others: one alignment), success = corner"
    echo "error under $(jq -r .tracking.convergence.success_px "$c") px. $(jq -r .tracking.convergence.trials "$c") trials per sigma, the same starts for every method."
    echo
    echo "| method | $(jq -r '.tracking.convergence.sigmas_px | map("σ=\(.)") | join(" | ")' "$c") | ms/alignment (mean over σ) |"
    echo "|---|$(jq -r '.tracking.convergence.sigmas_px | map("---") | join("|")' "$c")|---|"
    jq -r "$J"'.tracking.methods as $ms | .tracking.convergence.methods as $v | $ms[] | {key: ., value: $v[.]} | "| \(.key) | \(.value.rate | map(pct) | join(" | ")) | \(.value.ms_per_alignment | mean | r(2)) |"' "$c"
    echo
    echo "![convergence frequency](img/convergence_frequency.png)"
    echo
  fi
  if jq -e '.servo.scenarios' "$c" >/dev/null; then
    echo "### Servoing"
    echo
    echo "Converged: translation error < 1 mm and rotation error < 0.1° (the scenarios' default) within the scenario's iterations. \`visp-klimt\` is"
    echo "ViSP's photometric example scene: Klimt texture on a 0.6 m x 0.43 m plane, 320x240 image, fx = fy = 870,"
    echo "desired pose 1 m in front, start cMo = (0, 0, 1.2 m, θu = 15°, -5°, 20°); invjac's J⊕ are learned there"
    echo "within 30° and 0.3 m. Image trajectories: each corner's path, start (circle) and goal (cross); in the error"
    echo "plots ViSP's laws are dashed in the colour of invjac's law of the same kind (identical laws overlap)."
    echo
    for s in $(jq -r '.servo.scenarios | keys_unsorted[]' "$c"); do
      echo "#### $s"
      echo
      echo "| method | converged | iterations | final t (m) | final r (deg) | points left image | stop | learn (ms) | ms/iteration |"
      echo "|---|---|---|---|---|---|---|---|---|"
      jq -r --arg s "$s" "$J"'.servo.methods as $ms | .servo.scenarios[$s] as $v | $ms[] | {key: ., value: $v[.]} | "| \(.key) | \(.value.converged | yn) | \(.value.iterations) | \(.value.final_translation_error_m | g) | \(.value.final_rotation_error_deg | g) | \(.value.points_left_image | yn) | \(.value.stop_reason) | \(.value.learn_ms | r(0)) | \(.value.ms_per_iteration | g) |"' "$c"
      echo
      if [ -f "$img/servo_${s}_trajectories.png" ]; then
        echo "![$s image trajectories](img/servo_${s}_trajectories.png)"
      else
        echo "No image trajectories: in this scene the target fills the view and its corners stay outside the image."
      fi
      echo
      echo "![$s translation error](img/servo_${s}_translation.png)"
      echo "![$s rotation error](img/servo_${s}_rotation.png)"
      echo
    done
  fi
  if jq -e '.servo.study' "$c" >/dev/null; then
    echo "### Convergence-domain study"
    echo
    echo "Scenario $(jq -r .servo.study.scenario "$c"); invjac-servo's study levels (random-axis tilts orbiting the target centre with a"
    echo "translation, and rolls about the optical axis), the same initial poses for every method, $(jq -r .servo.study.trials "$c") trials per"
    echo "level (fewer than invjac-servo's default 100, to keep the report run short: one trial moves a rate by"
    echo "$(jq -r '100 / .servo.study.trials | round' "$c") points) and at most $(jq -r .servo.study.max_iterations "$c") iterations per trial. Success rate per level:"
    echo
    echo "| level | $(jq -r '.servo.study.methods | join(" | ")' "$c") |"
    echo "|---|$(jq -r '.servo.study.methods | map("---") | join("|")' "$c")|"
    jq -r "$J"'.servo.study as $st | $st.levels[] | . as $l | "| \($l.label) | \($st.methods | map($l.success_rate[.] | pct) | join(" | ")) |"' "$c"
    echo
    echo "![study tilt](img/study_tilt.png)"
    echo "![study roll](img/study_roll.png)"
    echo
  fi
}

# The closing note: every number from this run's outputs; the verdicts
# (ahead / level / behind) are computed from them, not written by hand.
summary_section() {
  local c=$1
  echo "## Summary: where invjac stands"
  echo
  echo "Generated from the numbers above (this run); each verdict compares invjac with the best other method on that measure."
  echo
  echo "**Tracking.**"
  jq -r "$J"'
    .tracking as $t | ($t.sequences | keys) as $seqs
    | ($t.methods | map(. as $m | {key: $m, value: ($seqs | map($t.sequences[.][$m] | select(.share_under_5px >= 0.99) | .ms_per_frame_median) | mean)}) | from_entries) as $ms
    | ([$t.methods[] | select(. != "invjac") | $ms[.] | select(. != null)] | min) as $best
    | "- Speed (\(if $ms.invjac < $best then "ahead" else "behind" end)): invjac tracks a frame in \($ms.invjac | r(2)) ms (median per dataset, averaged over the datasets each method holds, so restarts after losses do not count); "
      + ([$t.methods[] | select(. != "invjac") | "\(.) \($ms[.] / $ms.invjac | r(0))x that"] | join(", ")) + " (same process)."' "$c"
  jq -r "$J"'
    .tracking as $t | ($t.sequences | keys) as $seqs
    | ($t.methods | map(. as $m | {key: $m, value: ($seqs | map(select($t.sequences[.][$m].share_under_5px >= 0.99)) | length)}) | from_entries) as $held
    | ([$t.methods[] | select(. != "invjac") | $held[.]] | max) as $best
    | "- Robustness (\(if $held.invjac > $best then "ahead" elif $held.invjac == $best then "level" else "behind" end)): datasets with at least 99 % of frames under 5 px: "
      + ([$t.methods[] | "\(.) \($held[.])/\($seqs | length)"] | join(", ")) + "."' "$c"
  if jq -e '.tracking.convergence' "$c" >/dev/null; then
    jq -r "$J"'
      .tracking as $t | $t.convergence as $cv
      | def at($i): ([$t.methods[] | select(. != "invjac") | $cv.methods[.].rate[$i]] | max) as $b | $cv.methods.invjac.rate[$i] as $v
          | "at σ = \($cv.sigmas_px[$i]) px \(if $v > $b then "ahead" elif $v == $b then "level" else "behind" end): " + ([$t.methods[] | "\(.) \($cv.methods[.].rate[$i] | pct)"] | join(", "));
      ($cv.sigmas_px | length - 1) as $last | ($cv.sigmas_px | index(30)) as $i30
      | "- Convergence basin (aligned within 1 px) " + (if $i30 != null and $i30 != $last then at($i30) + "; " else "" end) + at($last) + "."' "$c"
  fi
  jq -r "$J"'
    .tracking as $t | ($t.sequences | keys) as $seqs
    | [$seqs[] | . as $s | ($t.methods | map(select(. != "invjac")) | map({m: ., e: $t.sequences[$s][.].corner_error_mean_px, ok: $t.sequences[$s][.].share_under_5px})
        | map(select(.ok >= 0.99)) | min_by(.e)) as $best
       | select($best != null and $best.e < $t.sequences[$s].invjac.corner_error_mean_px)
       | "\($s) (invjac \($t.sequences[$s].invjac.corner_error_mean_px | r(2)) px, \($best.m) \($best.e | r(2)) px)"]
    | if length > 0 then "- Accuracy (behind): on \(length) of \($seqs | length) datasets a method that holds the sequence is more accurate than invjac without refinement: " + join(", ") + "."
      else "- Accuracy (ahead): invjac has the lowest mean corner error of the methods that hold each dataset." end' "$c"
  if jq -e '.tracking.real' "$c" >/dev/null; then
    jq -r "$J"'
      .tracking.real as $r | $r.methods.invjac.ok_but_over_5px as $v
      | ([$r.methods | to_entries[] | select(.key != "invjac" and .key != $r.agreement_reference) | .value.ok_but_over_5px] | max) as $b
      | "- Real footage, mire-2 (\(if $v > $b then "behind" elif $v == $b then "level" else "ahead" end)): frames reported tracked but more than 5 px from \($r.agreement_reference): invjac \($v) of \($r.methods.invjac.frames) (worst \($r.methods.invjac.agreement_max_px | r(0)) px), "
        + ([$r.methods | to_entries[] | select(.key != "invjac" and .key != $r.agreement_reference) | "\(.key) \(.value.ok_but_over_5px)"] | join(", "))
        + (if $v > 0 then "; invjac'"'"'s loss test does not flag those frames." else "." end)' "$c"
  fi
  if [ -f "$work/mire-2/invjac-refine-vs-ecc.txt" ]; then
    echo "- With \`--refine\`, invjac-track is over 5 px from ECC on $(awk '$2 >= 5' "$work/mire-2/invjac-refine-vs-ecc.txt" | wc -l) mire-2 frames, at $(jq -r "$J"'.ms_per_frame_mean | r(2)' "$work/mire-2/invjac-refine.json") ms per frame (defaults: $(awk '$2 >= 5' "$work/mire-2/invjac-vs-ecc.txt" | wc -l) frames, $(jq -r "$J"'.ms_per_frame_mean | r(2)' "$work/mire-2/invjac.json") ms)."
  fi
  jq -r "$J"'
    .tracking as $t | ($t.sequences | keys) as $seqs
    | ($t.methods | map(. as $m | {key: $m, value: ($seqs | map($t.sequences[.][$m].learn_ms) | mean)}) | from_entries) as $init
    | ([$t.methods[] | select(. != "invjac") | $init[.]] | max) as $worst
    | "- Start-up (\(if $init.invjac > $worst then "behind" else "level" end)): invjac learns for \($init.invjac | r(0)) ms on frame 0 (mean over the datasets), against "
      + ([$t.methods[] | select(. != "invjac") | "\(.) \($init[.] | r(0)) ms"] | join(", ")) + "."' "$c"
  if jq -e '.servo.scenarios' "$c" >/dev/null; then
    echo
    echo "**Servoing.**"
    jq -r "$J"'
      .servo as $sv | ($sv.scenarios | keys_unsorted) as $sc
      | ($sv.methods | map(. as $m | {key: $m, value: ([$sc[] | select($sv.scenarios[.][$m].converged)] | length)}) | from_entries) as $n
      | ([$sv.methods[] | select(startswith("visp-")) | $n[.]] | max) as $bv
      | ([$n["jplus-intensity"], $n["jplus-points"]] | max) as $bj
      | "- Converged scenarios, invjac'"'"'s J⊕ laws against ViSP'"'"'s best (\(if $bj > $bv then "ahead" elif $bj == $bv then "level" else "behind" end)), of \($sc | length) (\($sc | join(", "))): "
        + ([$sv.methods[] | "\(.) \($n[.])"] | join(", ")) + "."' "$c"
    jq -r "$J"'
      .servo as $sv | ($sv.scenarios | keys_unsorted) as $sc
      | [$sc[] | select($sv.scenarios[.]["jplus-intensity"].converged | not)] as $fail
      | if ($fail | length) > 0 then "- invjac'"'"'s J⊕ on intensities does not converge on: " + ($fail | map(. + " (" + $sv.scenarios[.]["jplus-intensity"].stop_reason + ", t \($sv.scenarios[.]["jplus-intensity"].final_translation_error_m | g) m, r \($sv.scenarios[.]["jplus-intensity"].final_rotation_error_deg | g)°; visp-photometric " + (if $sv.scenarios[.]["visp-photometric"].converged then "converges" else "does not converge either" end) + ")") | join(", ")) + "."
        else "- invjac'"'"'s J⊕ on intensities converges on every scenario." end' "$c"
    jq -r "$J"'
      .servo as $sv | ($sv.scenarios | keys_unsorted) as $sc
      | [$sc[] | . as $s | select(["ibvs-current", "ibvs-desired", "ibvs-mean"] | map($sv.scenarios[$s][.].converged != $sv.scenarios[$s]["visp-" + .].converged) | any)] as $diff
      | "- invjac'"'"'s IBVS laws and vpServo'"'"'s have the same outcome on \(($sc | length) - ($diff | length)) of \($sc | length) scenarios"
        + (if ($diff | length) > 0 then "; they differ on " + ($diff | join(", ")) + " (see the tables)" else "" end) + "."' "$c"
    jq -r "$J"'
      .servo as $sv | ($sv.scenarios | keys_unsorted) as $sc
      | ([$sc[] | $sv.scenarios[.]["jplus-intensity"].ms_per_iteration] | mean) as $a
      | ([$sc[] | $sv.scenarios[.]["visp-photometric"].ms_per_iteration] | mean) as $b
      | "- Cost per iteration (\(if $a < $b then "ahead" else "behind" end), mean over scenarios): jplus-intensity \($a | r(2)) ms, photometric \([$sc[] | $sv.scenarios[.]["photometric"].ms_per_iteration] | mean | r(2)) ms, visp-photometric \($b | r(2)) ms; but learning the intensity J⊕ took \([$sc[] | $sv.scenarios[.]["jplus-intensity"].learn_ms] | mean / 1000 | r(1)) s per scenario (ViSP'"'"'s laws need no learning)."' "$c"
  fi
  if jq -e '.servo.study' "$c" >/dev/null; then
    jq -r "$J"'
      .servo.study as $st
      | ($st.methods | map(. as $m | {key: $m, value: ([$st.levels[].success_rate[$m]] | mean)}) | from_entries) as $s
      | ([$st.methods[] | select(startswith("visp-")) | $s[.]] | max) as $bv
      | ([$s["jplus-intensity"], $s["jplus-points"]] | max) as $bj
      | "- Convergence domain (\(if $bj > $bv then "ahead" elif $bj == $bv then "level" else "behind" end); \($st.scenario), mean success over the \($st.levels | length) levels, \($st.trials) trials each): "
        + ([$st.methods[] | "\(.) \($s[.] | pct)"] | join(", ")) + "."' "$c"
  fi
  echo
}

{
  echo "# Results"
  echo
  echo "Generated by \`scripts/make-report.sh\`; the runs took ${run_seconds} s. Every number below comes from that run;"
  echo "rerun the script to regenerate this file and \`docs/img/\` (the summary is at the end)."
  echo
  echo "## Machine"
  echo
  echo '```'
  lscpu | grep -E '^(Model name|CPU\(s\)|Thread\(s\) per core|Core\(s\) per socket|CPU max MHz)' || true
  echo "nproc: $(nproc)"
  echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "compiler: $(c++ --version | head -1)"
  [ $have_visp = 1 ] && echo "ViSP: $(jq -r .visp_version "$work/visp/compare.json")"
  echo "settings: CONV_TRIALS=$conv_trials STUDY_TRIALS=$study_trials STUDY_ITERATIONS=$study_iterations FRAMES=$frames"
  echo '```'
  echo
  echo "The machine is shared (other jobs were running): absolute times are noisy; ratios measured in the same"
  echo "process (the ViSP comparison runs every method in one program) are the numbers to compare."
  echo
  echo "## Commands"
  echo
  echo "\`scripts/make-report.sh\` ran these (BUILD is the build directory, OUT the raw-output directory, \`out/report\` by default):"
  echo
  # scripts/check-docs.py leaves the report's run to this script.
  echo "<!-- not run: the report's whole run (scripts/make-report.sh, tens of minutes); BUILD and OUT are placeholders -->"
  echo '```sh'
  cat "$cmdlog"
  echo '```'
  echo
  echo "## Tracking: invjac on the bundled datasets (invjac-track, default settings)"
  echo
  echo "Corner error: RMS over the 4 corners of the distance to the ground truth, lost frames counted with the"
  echo "corners they report. Times: tracking alone, frames 1..N-1."
  echo
  echo "| sequence | frames | lost | first lost | error mean (px) | error median (px) | under 5 px | learn (ms) | ms/frame (mean) |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for n in "${datasets[@]}"; do
    jq -r --arg n "$n" "$J"'"| \($n) | \(.frames) | \(.lost_frames) | \(.first_lost_frame | fl) | \(.corner_error_mean_px | r(2)) | \(.corner_error_median_px | r(2)) | \(.share_under_5px | pct) | \(.learn_ms | r(0)) | \(.ms_per_frame_mean | r(3)) |"' "$work/track/$n.json"
  done
  echo
  if [ $have_visp = 0 ]; then
    for n in "${datasets[@]}"; do
      for k in 0050 0099; do
        [ -f "$img/invjac_track_${n}_$k.png" ] && echo "![$n frame $k](img/invjac_track_${n}_$k.png)"
      done
    done
    echo
  fi
  if [ $have_bench = 1 ]; then
    echo "## Tracking: invjac against its baselines (invjac-bench)"
    echo
    echo "Convergence frequency (4 template corners perturbed by Gaussian noise of sigma px, aligned on the"
    echo "unperturbed frame, converged when under 1 px corner error), then speed on \`datasets/slow\`:"
    echo
    echo '```'
    # The output folder is this machine's: shown as OUT, as in the commands.
    sed "s|$work|OUT|g" "$work/bench-convergence.txt"
    echo
    cat "$work/bench-speed.txt"
    echo '```'
    echo
  fi
  [ -f "$work/bench-eval.json" ] && eval_section
  [ -f "$work/bench-pot.json" ] && pot_section
  [ $have_mire = 1 ] && mire_section
  if [ $have_visp = 0 ]; then
    echo "## Servoing: invjac-servo on the paper's scenarios"
    echo
    echo "Converged: translation error < 1 mm and rotation error < 0.1° (the scenarios' default) within the scenario's iterations."
    echo
    for s in "${scenarios[@]}"; do
      echo "### $s"
      echo
      echo "| method | converged | iterations | final t (m) | final r (deg) | points left image | stop | learn (ms) | ms/iteration |"
      echo "|---|---|---|---|---|---|---|---|---|"
      jq -r "$J"'.methods | to_entries[] | "| \(.key) | \(.value.converged | yn) | \(.value.iterations) | \(.value.final_translation_error_m | g) | \(.value.final_rotation_error_deg | g) | \(.value.points_left_image | yn) | \(.value.stop_reason // "–") | \(.value.learn_ms | r(0)) | \(.value.ms_per_iteration | g) |"' "$work/servo/$s/summary.json"
      echo
      for mth in $(jq -r '.methods | keys_unsorted[]' "$work/servo/$s/summary.json"); do
        echo "![$s $mth trajectories](img/servo_${s}_${mth}_trajectories.png) ![$s $mth errors](img/servo_${s}_${mth}_errors.png)"
      done
      echo
    done
    echo "## Convergence-domain study (invjac-servo --study, $study_trials trials per level, $study_iterations iterations)"
    echo
    echo '```'
    cat "$work/study.txt"
    echo '```'
    echo
    echo "![study tilt](img/study_tilt.png) ![study roll](img/study_roll.png)"
    echo
    echo "## Comparison with ViSP"
    echo
    echo "ViSP not installed: the comparison was skipped. Install it and rerun with \`scripts/compare-visp.sh\` or"
    echo "this script (\`apt-get install libvisp-dev visp-images-data\`)."
  else
    visp_section "$work/visp/compare.json"
    summary_section "$work/visp/compare.json"
  fi
  heldout_section
} >"$results.tmp"
mv "$results.tmp" "$results"
echo "make-report: wrote $results and $(ls "$img" | wc -l) figures ($(du -sh "$img" | cut -f1)) in $(( $(date +%s) - start )) s" >&2
