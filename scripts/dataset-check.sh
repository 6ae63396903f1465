# Sourced by make-datasets.sh and make-heldout.sh: compares a regenerated
# sequence folder with the committed one.
#
#   same_sequence GENERATED COMMITTED NAME   # 0 when they match; says each difference on stderr
#
# CSV/JSON must match byte for byte. PNG bytes may differ between zlib
# builds, so a PNG that differs is compared by pixels where ImageMagick's
# `compare` is present.
same_sequence() {
  local gen=$1 ref=$2 name=$3 status=0 f rel
  for f in groundtruth.csv poses.csv camera.json target.json meta.json; do
    cmp -s "$gen/$f" "$ref/$f" || { echo "differs: $name/$f" >&2; status=1; }
  done
  for f in "$gen"/frames/*.png "$gen/texture.png"; do
    rel=${f#"$gen/"}
    cmp -s "$f" "$ref/$rel" && continue
    if command -v compare >/dev/null && [[ $(compare -metric AE "$f" "$ref/$rel" null: 2>&1) == 0 ]]; then continue; fi
    echo "differs: $name/$rel" >&2
    status=1
  done
  return $status
}
