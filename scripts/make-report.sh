#!/usr/bin/env bash
# Regenerates docs/RESULTS.md and its figures under docs/img/ in one run:
# invjac-track on every bundled dataset, invjac-bench-track (when built),
# invjac-servo on the paper's scenarios, and, when ViSP is installed, the
# side-by-side comparison invjac-compare-visp (tracking, convergence
# frequency, servoing, convergence-domain study). Without ViSP the comparison
# sections say so and invjac's own study and figures stand in.
#   OUT=DIR           raw outputs (default out/report; docs/ gets the figures)
#   BUILD_DIR=DIR     build directory (default build)
#   STUDY_TRIALS=N    convergence-domain trials per level (default 10)
#   STUDY_ITERATIONS=N  iterations per study trial (default 200)
#   CONV_TRIALS=N     convergence-frequency trials per sigma (default 100)
#   FRAMES=N          frames per sequence in the comparison (default 0: all)
#   REPORT_ONLY=1     rewrite RESULTS.md and docs/img from the outputs already in OUT (no runs)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
work=${OUT:-$root/out/report}
jobs=${JOBS:-$(nproc)}
study_trials=${STUDY_TRIALS:-10}
study_iterations=${STUDY_ITERATIONS:-200}
conv_trials=${CONV_TRIALS:-100}
frames=${FRAMES:-0}
img=$root/docs/img
results=$root/docs/RESULTS.md
cd "$root"

command -v jq >/dev/null || "$root/scripts/install-deps.sh" jq
start=$(date +%s)
started_utc=$(date -u +%Y-%m-%dT%H:%M:%SZ)

# ---- build ------------------------------------------------------------------
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} >/dev/null
targets=$(cmake --build "$build" --target help)
want=(invjac-track invjac-servo)
have_bench=0; have_visp=0
grep -q invjac-bench-track <<<"$targets" && { want+=(invjac-bench-track); have_bench=1; }
grep -q invjac-compare-visp <<<"$targets" && { want+=(invjac-compare-visp); have_visp=1; }
for t in "${want[@]}"; do cmake --build "$build" --target "$t" -j "$jobs" >/dev/null; done
track=$build/apps/invjac-track
servo=$build/apps/invjac-servo
bench=$build/bench/invjac-bench-track
compare=$build/compare/invjac-compare-visp

report_only=${REPORT_ONLY:-0}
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
put_img() { mkdir -p "$(dirname "$2")" && cp "$1" "$2"; }

datasets=()
for d in datasets/*/; do [ -d "$d/frames" ] && datasets+=("$(basename "$d")"); done
scenarios=(paper-rot50 paper-rot160 paper-rot180 paper-complex)

# ---- invjac apps ------------------------------------------------------------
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
fi
for s in "${scenarios[@]}"; do
  run "$servo" --scenario "$s" --method all --out "$work/servo/$s" --quiet >"$work/servo-$s.txt"
done
if [ $have_visp = 1 ]; then
  run "$compare" --out "$work/visp" --datasets datasets --trials "$conv_trials" --study-trials "$study_trials" \
    --study-iterations "$study_iterations" --frames "$frames" --quiet >"$work/visp.txt"
else
  run "$servo" --study --scenario paper-rot50 --method all --trials "$study_trials" --study-iterations "$study_iterations" \
    --out "$work/study" --quiet >"$work/study.txt"
fi
echo "$(( $(date +%s) - start )) $started_utc" >"$work/run.txt"
fi  # report_only
read -r run_seconds started_utc <"$work/run.txt"

# ---- figures ----------------------------------------------------------------
if [ $have_visp = 1 ]; then
  for f in "$work"/visp/img/*.png; do put_img "$f" "$img/$(basename "$f")"; done
else
  for n in "${datasets[@]}"; do
    for k in 0050 0099; do
      [ -f "$work/track/$n-overlay/$k.png" ] && put_img "$work/track/$n-overlay/$k.png" "$img/invjac_track_${n}_$k.png"
    done
  done
  for s in "${scenarios[@]}"; do
    for m in $(jq -r '.methods | keys_unsorted[]' "$work/servo/$s/summary.json"); do
      put_img "$work/servo/$s/$m/image_trajectories.png" "$img/servo_${s}_${m}_trajectories.png"
      put_img "$work/servo/$s/$m/errors.png" "$img/servo_${s}_${m}_errors.png"
    done
  done
  for f in success_tilt success_roll; do
    [ -f "$work/study/$f.png" ] && put_img "$work/study/$f.png" "$img/study_${f#success_}.png"
  done
fi

# ---- RESULTS.md -------------------------------------------------------------
# The ViSP comparison section, from invjac-compare-visp's compare.json.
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
  echo "  the same 8-DOF homography in SL(3) coordinates. Every method goes through invjac's tracking loop and"
  echo "  the same loss test (robust NCC of a 400-point grid with the frame-0 template); a lost frame restarts"
  echo "  from the last good estimate. ms/frame is the whole track() call, loss test included."
  echo "- **Servoing.** invjac's laws (invjac-servo's methods) and ViSP's: vpServo (EYEINHAND_CAMERA,"
  echo "  PSEUDO_INVERSE, gain = the scenario's lambda) on the 4 corners as vpFeaturePoint with"
  echo "  vpServo::CURRENT / DESIRED / MEAN interaction matrices, and photometric servoing on vpFeatureLuminance"
  echo "  with the Levenberg-Marquardt-like law of ViSP's photometricVisualServoing example (L and H = LᵀL at"
  echo "  the desired image, mu = 0.01 then 0.0001 after 90 iterations, lambda = 30 over its 40 ms sampling"
  echo "  time: twist = -1.2 (H + mu diag H)⁻¹ Lᵀ (I - I*)), on full-resolution views. All run in invjac's servo"
  echo "  loop on views rendered by invjac's ViewRenderer, so every method sees identical images."
  echo
  echo "### Tracking on the bundled datasets"
  echo
  echo "| sequence | method | lost | first lost | error mean (px) | error median (px) | under 5 px | init (ms) | ms/frame |"
  echo "|---|---|---|---|---|---|---|---|---|"
  jq -r "$J"'.tracking.methods as $ms | .tracking.sequences | to_entries[] | .key as $s | .value as $v | $ms[] | {key: ., value: $v[.]} | "| \($s) | \(.key) | \(.value.lost_frames) | \(if .value.first_lost_frame < 0 then "–" else .value.first_lost_frame end) | \(.value.corner_error_mean_px | r(2)) | \(.value.corner_error_median_px | r(2)) | \(.value.share_under_5px | pct) | \(.value.learn_ms | r(0)) | \(.value.ms_per_frame_mean | r(2)) |"' "$c"
  echo
  echo "Overlays (white: ground truth; a thin line marks a frame reported lost):"
  echo
  for n in $(jq -r '.tracking.sequences | keys[]' "$c"); do echo "![tracking $n](img/track_$n.png)"; echo; done
  if jq -e '.tracking.real' "$c" >/dev/null; then
    echo "### Real sequence: ViSP's mire-2 (no ground truth)"
    echo
    echo "$(jq -r '.tracking.real.methods.invjac.frames' "$c") frames of \`ViSP-images/mire-2\`. Initial corners chosen by hand on the first"
    echo "frame, inside the black face of the target: \`$(jq -r '.tracking.real.init | map(tostring) | join(",")' "$c")\`"
    echo "(TL, TR, BR, BL). Agreement: corner RMS distance to invjac's corners on frames both report tracked."
    echo
    echo "| method | lost | first lost | ms/frame | agreement frames | agreement mean (px) | agreement median (px) | agreement under 5 px |"
    echo "|---|---|---|---|---|---|---|---|"
    jq -r "$J"'.tracking.methods as $ms | .tracking.real.methods as $v | $ms[] | {key: ., value: $v[.]} | "| \(.key) | \(.value.lost_frames) | \(if .value.first_lost_frame < 0 then "–" else .value.first_lost_frame end) | \(.value.ms_per_frame_mean | r(2)) | \(.value.agreement_frames | num) | \(.value.agreement_mean_px | r(2)) | \(.value.agreement_median_px | r(2)) | \(.value.agreement_share_under_5px | pct) |"' "$c"
    echo
    echo "![tracking mire-2](img/track_mire-2.png)"
    echo
  fi
  if jq -e '.tracking.convergence' "$c" >/dev/null; then
    echo "### Convergence frequency"
    echo
    echo "Template: frame 0 of \`datasets/$(jq -r .tracking.convergence.dataset "$c")\` at its ground-truth corners. Each trial perturbs every corner"
    echo "coordinate by Gaussian noise of sigma px (redrawn until the quadrilateral is convex), every method aligns"
    echo "once from there on the same frame (invjac: one cascade pass; ViSP: one track() call), success = corner"
    echo "error under $(jq -r .tracking.convergence.success_px "$c") px. $(jq -r .tracking.convergence.trials "$c") trials per sigma, the same starts for every method."
    echo
    echo "| method | $(jq -r '.tracking.convergence.sigmas_px | map("σ=\(.)") | join(" | ")' "$c") | ms/alignment (mean over σ) |"
    echo "|---|$(jq -r '.tracking.convergence.sigmas_px | map("---") | join("|")' "$c")|---|"
    jq -r "$J"'.tracking.methods as $ms | .tracking.convergence.methods as $v | $ms[] | {key: ., value: $v[.]} | "| \(.key) | \(.value.rate | map(pct) | join(" | ")) | \((.value.ms_per_alignment | add / length) | r(2)) |"' "$c"
    echo
    echo "![convergence frequency](img/convergence_frequency.png)"
    echo
  fi
  if jq -e '.servo.scenarios' "$c" >/dev/null; then
    echo "### Servoing"
    echo
    echo "\`visp-klimt\` is ViSP's photometric example scene: Klimt texture on a 0.6 m x 0.43 m plane, 320x240 image,"
    echo "fx = fy = 870, desired pose 1 m in front, start cMo = (0, 0, 1.2 m, θu = 15°, -5°, 20°); invjac's J⊕ are"
    echo "learned there within 30° and 0.3 m. Image trajectories: each corner's path, start (circle) and goal (cross)."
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
      echo "![$s translation error](img/servo_${s}_translation.png) ![$s rotation error](img/servo_${s}_rotation.png)"
      echo
    done
  fi
  if jq -e '.servo.study' "$c" >/dev/null; then
    echo "### Convergence-domain study"
    echo
    echo "Scenario $(jq -r .servo.study.scenario "$c"); invjac-servo's study levels (random-axis tilts orbiting the target centre with a"
    echo "translation, and rolls about the optical axis), the same initial poses for every method, $(jq -r .servo.study.trials "$c") trials per"
    echo "level (fewer than invjac-servo's default 100, to keep the report run short) and at most"
    echo "$(jq -r .servo.study.max_iterations "$c") iterations per trial. Success rate per level:"
    echo
    echo "| level | $(jq -r '.servo.study.methods | join(" | ")' "$c") |"
    echo "|---|$(jq -r '.servo.study.methods | map("---") | join("|")' "$c")|"
    jq -r "$J"'.servo.study as $st | $st.levels[] | . as $l | "| \($l.label) | \($st.methods | map($l.success_rate[.] | pct) | join(" | ")) |"' "$c"
    echo
    echo "![study tilt](img/study_tilt.png) ![study roll](img/study_roll.png)"
    echo
  fi
}
J='def num: if . == null then "–" else . end;
   def r(n): if . == null then "–" else (. * pow(10; n) | round / pow(10; n) | tostring) end;
   def absv: if . < 0 then -. else . end;
   def sci: (absv | log10 | floor) as $e | (. / pow(10; $e) * 10 | round / 10) as $m
            | if ($m | absv) >= 10 then "\($m / 10)e\($e + 1)" else "\($m)e\($e)" end;
   def g: if . == null then "–" elif . == 0 then "0" elif (absv < 0.01) then sci
          elif (absv < 1) then r(4) else r(3) end;
   def pct: if . == null then "–" else (. * 100 | round | tostring) + " %" end;
   def yn: if . then "yes" else "no" end;'
{
  echo "# Results"
  echo
  echo "Generated by \`scripts/make-report.sh\` on $started_utc; the runs took ${run_seconds} s. Every number below comes from that run;"
  echo "rerun the script to regenerate this file and \`docs/img/\`."
  echo
  echo "## Machine"
  echo
  echo '```'
  lscpu | grep -E '^(Model name|CPU\(s\)|Thread\(s\) per core|Core\(s\) per socket|CPU max MHz)' || true
  echo "nproc: $(nproc)"
  echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "commit: $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)$(git -C "$root" diff --quiet 2>/dev/null || echo ' (with uncommitted changes)')"
  [ $have_visp = 1 ] && echo "ViSP: $(jq -r .visp_version "$work/visp/compare.json")"
  echo '```'
  echo
  echo "The machine is shared (other jobs were running): absolute times are noisy; ratios measured in the same"
  echo "process (the ViSP comparison runs every method in one program) are the numbers to compare."
  echo
  echo "## Commands"
  echo
  echo "BUILD is the build directory, OUT the raw-output directory (\`out/report\` by default)."
  echo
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
    jq -r --arg n "$n" "$J"'"| \($n) | \(.frames) | \(.lost_frames) | \(.first_lost_frame | num) | \(.corner_error_mean_px | r(2)) | \(.corner_error_median_px | r(2)) | \(.share_under_5px | pct) | \(.learn_ms | r(0)) | \(.ms_per_frame_mean | r(3)) |"' "$work/track/$n.json"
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
    echo "## Tracking: invjac against its baselines (invjac-bench-track)"
    echo
    echo "Convergence frequency (4 template corners perturbed by Gaussian noise of sigma px, aligned on the"
    echo "unperturbed frame, converged when under 1 px corner error), then speed on \`datasets/slow\`:"
    echo
    echo '```'
    cat "$work/bench-convergence.txt"
    echo
    cat "$work/bench-speed.txt"
    echo '```'
    echo
  fi
  echo "## Servoing: invjac-servo on the paper's scenarios"
  echo
  echo "Converged: translation error < 1 cm and rotation error < 1° within the scenario's iterations."
  echo
  for s in "${scenarios[@]}"; do
    echo "### $s"
    echo
    echo "| method | converged | iterations | final t (m) | final r (deg) | points left image | stop | learn (ms) | ms/iteration |"
    echo "|---|---|---|---|---|---|---|---|---|"
    jq -r "$J"'.methods | to_entries[] | "| \(.key) | \(.value.converged | yn) | \(.value.iterations) | \(.value.final_translation_error_m | g) | \(.value.final_rotation_error_deg | g) | \(.value.points_left_image | yn) | \(.value.stop_reason // "–") | \(.value.learn_ms | r(0)) | \(.value.ms_per_iteration | g) |"' "$work/servo/$s/summary.json"
    echo
    if [ $have_visp = 0 ]; then
      for m in $(jq -r '.methods | keys_unsorted[]' "$work/servo/$s/summary.json"); do
        echo "![$s $m trajectories](img/servo_${s}_${m}_trajectories.png) ![$s $m errors](img/servo_${s}_${m}_errors.png)"
      done
      echo
    fi
  done
  if [ $have_visp = 0 ]; then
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
  fi
} >"$results.tmp"
mv "$results.tmp" "$results"
echo "make-report: wrote $results and $(ls "$img" | wc -l) figures ($(du -sh "$img" | cut -f1)) in $(( $(date +%s) - start )) s" >&2
