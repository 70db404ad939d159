#!/usr/bin/env bash
# Small collect/train/evaluate run whose outputs must be byte-identical before and after the restructuring.
# usage: snapshot.sh SRC_DIR TAG   (SRC_DIR's vglb package is imported)
set -euo pipefail
SRC=$1; TAG=$2
export PYTHONPATH=$SRC VGLB_CACHE=/tmp/cmp/cache
cd /tmp/cmp
rm -rf run && mkdir run && cd run
cp /work/main/vglb/models/selector_grasp.pt sel.pt
V=/work/main/.venv/bin/python
$V -c "import vglb; print(vglb.__file__)"
$V -m vglb.cli collect --task grasp --split test --out lg --limit 4 --repeats 2 --workers 1 --source multiview --extra-views 1
$V -m vglb.cli collect --task push --split test --out lp --limit 4 --repeats 2 --workers 1
$V -m vglb.cli train --task push --data lp --out selp.pt --epochs 1 --batch 2
$V -m vglb.cli evaluate --task grasp --split test --selector sel.pt --labels lg --out eg --limit 4 --workers 1 --videos 0
$V -m vglb.cli evaluate --task push --split test --selector selp.pt --labels lp --out ep --limit 4 --workers 1 --videos 0 --protocols random,front
$V -m vglb.cli dataset info lg --json > lg_info.json
cd /tmp/cmp && rm -rf $TAG && mv run $TAG
find $TAG -type f ! -name '*.pt' -o -name 'selp.pt' -type f | sort | xargs sha256sum > $TAG.sha
