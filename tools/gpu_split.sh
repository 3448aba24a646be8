#!/usr/bin/env bash
# Re-cut gpu-stage's two halves (.gpu-a/part-aa, .gpu-b/part-ab, 45.7 MB each) into N equal parts,
# .gpu-1 … .gpu-N (git-ignored), and print the N device calls that stage them. A call carries the checkout
# beside its part, 64 MiB at most; the checkout grows with every study save and report (21.5 MB after save
# 0034), so from then a half no longer fits beside it and three parts of ~30 MB do. The last part carries
# join.sh, which reassembles the archive on the GPU machine, checks its sha256 and unpacks it into
# /tmp/site, as gpu-stage's unpack.sh does; tools/device_segment.sh then finds /tmp/site ready.
#
#   tools/gpu_split.sh [N]      (default 3; run from the project root after ../shared/tools/gpu-stage)
#
# GPU_STAGE_TMP and GPU_SITE_PARENT (default /tmp/gpu-stage and /tmp) move where join.sh works (the tests).
set -euo pipefail
cd "$(git rev-parse --show-toplevel)"
n=${1:-3}
case "$n" in '' | *[!0-9]* | 0 | 1) echo "gpu_split: N must be a whole number of at least 2, not '$n'" >&2; exit 2 ;; esac
[ -s .gpu-a/part-aa ] && [ -s .gpu-b/part-ab ] || {
  echo "gpu_split: .gpu-a/part-aa or .gpu-b/part-ab is missing: run ../shared/tools/gpu-stage first" >&2
  exit 2
}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat .gpu-a/part-aa .gpu-b/part-ab > "$tmp/site.tar.xz"
sum=$(sha256sum "$tmp/site.tar.xz" | cut -d' ' -f1)
size=$(stat -c %s "$tmp/site.tar.xz")
split -b $(((size + n - 1) / n)) -d -a 3 "$tmp/site.tar.xz" "$tmp/part."
rm -rf .gpu-[0-9]*
for i in $(seq 1 "$n"); do
  mkdir ".gpu-$i"
  mv "$tmp/part.$(printf %03d $((i - 1)))" ".gpu-$i/part"
done
cat > ".gpu-$n/join.sh" <<JOIN
#!/usr/bin/env bash
# Reassemble the $n parts of gpu-stage's archive (1 to $((n - 1)) staged by the calls before) and unpack it.
set -euo pipefail
stage=\${GPU_STAGE_TMP:-/tmp/gpu-stage} dest=\${GPU_SITE_PARENT:-/tmp}
if [ -d "\$dest/site/warp" ]; then echo "gpu_split: \$dest/site already unpacked"; exit 0; fi
parts=()
for i in \$(seq 1 $((n - 1))); do
  [ -s "\$stage/part.\$i" ] || { echo "gpu_split: \$stage/part.\$i is missing: this machine is fresh; make calls 1 to $n again, back to back" >&2; exit 3; }
  parts+=("\$stage/part.\$i")
done
cat "\${parts[@]}" "\$(dirname "\$0")/part" > "\$stage/site.tar.xz"
echo "$sum  \$stage/site.tar.xz" | sha256sum -c --quiet - || { echo "gpu_split: checksum mismatch: run gpu-stage and gpu_split again, then the $n calls" >&2; exit 4; }
xz -d -T0 < "\$stage/site.tar.xz" | tar -x -C "\$dest"
rm -f "\$stage/site.tar.xz" "\${parts[@]}"
echo "gpu_split: unpacked $n parts into \$dest/site"
JOIN
chmod +x ".gpu-$n/join.sh"
echo "gpu_split: $n parts of $(du -h .gpu-1/part | cut -f1) beside a checkout of $(git ls-files -z | xargs -0 -r du -ch | tail -1 | cut -f1)."
echo "Make these $n device calls back to back (a machine stays warm only ~30 s between calls):"
for i in $(seq 1 $((n - 1))); do
  echo "  $i. carry [\".gpu-$i\"]   command: mkdir -p /tmp/gpu-stage && cp .gpu-$i/part /tmp/gpu-stage/part.$i"
done
echo "  $n. carry [\".gpu-$n\"]   command: bash .gpu-$n/join.sh && <your command, e.g. tools/device_segment.sh study seg1 400 tests>"
