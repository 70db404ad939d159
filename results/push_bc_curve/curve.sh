#!/bin/bash
# The BC learning curve's runs, one after another on one core:
#   results/push_bc_curve/curve.sh VIEW:HEAD:DEMOS:SEED ...
# trains out/bc/demosPOOL/VIEW_HEAD_DEMOS[_sSEED].pt on DEMOS of data/demos/w3_ml
# (drawn with SEED; "all" takes every demo) and tests it on the 50 spread
# push test configs from the front and from random cameras, into
# results/push_bc_curve/demosPOOL/, POOL being how many demos data/demos/w3_ml
# holds now (rounds of `vglb demos --task push --memoryless --noise 0.005`):
# a bigger pool gets folders of its own. Run it only while no collection adds
# to the pool. A point whose results exist is skipped, so the queue resumes
# where it stopped; WAIT_PID: start once that process has ended.
set -e
cd "$(dirname "$0")/../.."
source .venv/bin/activate
while [ -n "$WAIT_PID" ] && kill -0 "$WAIT_PID" 2>/dev/null; do sleep 10; done
pool=demos$(find data/demos/w3_ml -name '*.npz' | wc -l)
mkdir -p out/bc/$pool results/push_bc_curve/$pool
for cell in "$@"; do
  IFS=: read -r view head demos seed <<< "$cell"
  name=${view}_${head}_${demos}; [ "$seed" = 0 ] || name=${name}_s$seed
  limit=(--limit "$demos"); [ "$demos" = all ] && limit=()
  [ -f results/push_bc_curve/$pool/$name/results.json ] && continue
  [ -f out/bc/$pool/$name.pt ] || vglb train-policy --task push --kind bc --demos data/demos/w3_ml \
      --shift 4 --view "$view" --head "$head" "${limit[@]}" --seed "$seed" \
      --out out/bc/$pool/$name.pt > results/push_bc_curve/$pool/train_$name.log 2>&1
  vglb evaluate --task push --split test --spread 50 --protocols front,random --policies-only \
      --policy abstract_3d_image=out/bc/$pool/$name.pt --workers 1 --videos 0 --out results/push_bc_curve/$pool/$name
done
