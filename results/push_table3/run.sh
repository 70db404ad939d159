#!/bin/bash
# Table 3 with the shipped recipe (500 demos, shift 4, seed 1; SEED=N for another draw and
# initialisation, HEADS="phased" for fewer heads): for each head, a front-trained and
# a multi-view-trained model drawn from the same demos (the draw and the batch order depend only
# on the seed and the pool, not the camera), each tested from the front and from random cameras
# on all 200 push test configs and on 50 spread train configs:
#   [SEED=2] [HEADS=phased] results/push_table3/run.sh   (resumes: a model or a run that exists is kept)
# Models in out/bc/table3/ (ignored), runs in results/push_table3/{test,train}_HEAD[_sSEED]/
# (no suffix for seed 1).
# The front model runs as abstract_3d_image, the multi-view one as abstract_3d_image_multi: each
# evaluation's results.json then holds the 2 x 2 as `table3`. Run it only while no collection
# adds to data/demos/w3_ml.
set -e
SEED=${SEED:-1}
HEADS=${HEADS:-phased paper}
suffix=; [ "$SEED" = 1 ] || suffix=_s$SEED
cd "$(dirname "$0")/../.."
source .venv/bin/activate
mkdir -p out/bc/table3
find data/demos/w3_ml -name '*.npz' | wc -l > results/push_table3/pool_size$suffix.txt
train() {  # VIEW HEAD, in the background: one core each
  local m=out/bc/table3/$1_$2_500_s$SEED.pt
  [ -f "$m" ] || vglb train-policy --task push --kind bc --demos data/demos/w3_ml --shift 4 --view "$1" \
      --head "$2" --limit 500 --seed "$SEED" --out "$m" > results/push_table3/train_$1_$2$suffix.log 2>&1
}
for head in $HEADS; do
  train front $head & train random $head & wait
done
for head in $HEADS; do
  for split in test train; do
    spread=(); [ $split = train ] && spread=(--spread 50)
    run=results/push_table3/${split}_$head$suffix
    [ -f $run/results.json ] || vglb evaluate --task push --split $split \
        "${spread[@]}" --protocols random,front --policies-only \
        --policy abstract_3d_image=out/bc/table3/front_${head}_500_s$SEED.pt \
        --policy abstract_3d_image_multi=out/bc/table3/random_${head}_500_s$SEED.pt \
        --workers 2 --videos 0 --out $run
  done
done
