#!/bin/sh
# checkpoint_h5dump.sh H5DUMP FILE: h5dump reads a grainpress checkpoint
# whole (every dataset through its Fletcher32 filter, every attribute) and
# lists the H5MD root and the particle positions.  Run by ctest
# (tests/engine/checkpoint.cmake) on the file test_checkpoint_roundtrip leaves.
set -eu
h5dump=$1
file=$2
test -s "$file" || { echo "no checkpoint $file"; exit 1; }
"$h5dump" "$file" > h5dump_full.txt || { echo "h5dump $file failed"; exit 1; }
"$h5dump" -n "$file" > h5dump_list.txt || { echo "h5dump -n $file failed"; exit 1; }
for obj in 'group      /h5md$' 'group      /h5md/creator$' 'group      /particles/grains$' \
           'dataset    /particles/grains/position/value$' 'dataset    /particles/grains/radius$' \
           'group      /grainpress/params$' 'dataset    /grainpress/history/pair_ids$'; do
  grep -q " $obj" h5dump_list.txt || { echo "h5dump -n does not list: $obj"; exit 1; }
done
grep -q '"grainpress"' h5dump_full.txt || { echo "no creator name in the dump"; exit 1; }
grep -q 'DATASET "value"' h5dump_full.txt || { echo "no position values in the dump"; exit 1; }
echo "h5dump read $file: $(wc -l < h5dump_full.txt) lines, $(grep -c dataset h5dump_list.txt) datasets"
