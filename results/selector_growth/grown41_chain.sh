#!/bin/bash
# The shipped grasp selector (36 keys) grown by the keys of g36 (top-band pinch) and g37-g40
# (wall-edge pinches) on their train-xl 520 labels alone, then executed on the test split beside it.
# Rule fixed before any test result (2026-12-17): ship the grown selector if, on its training
# codes, it keeps at least 0.99 of the choices where no added behavior is better (vglb train
# --add-to reports it), so that every behavior of the library can be chosen; the test split is
# reported, not used to decide.
cd "$(git rev-parse --show-toplevel)"
W=g37_wall_edge_+u_el45_in15,g38_wall_edge_-u_el45_in15,g39_wall_edge_+v_el45_in15,g40_wall_edge_-v_el45_in15
while pgrep -f "grasp_train_xl520_wall " > /dev/null; do sleep 20; done
.venv/bin/vglb collect --task grasp --split train-xl --limit 520 --behaviors g36_band_top_+y_el90_yaw0_t06,$W \
    --reuse data/labels/w3/grasp_train_xl520_wall --out data/labels/w3/grasp_train_xl520_g36_40 --extra-views 5 \
    --workers 2 > out/logs/grasp_train_xl520_g36_40.log 2>&1 || exit 1
while pgrep -f "grasp_test37 " > /dev/null; do sleep 20; done
.venv/bin/vglb collect --task grasp --split test --reuse data/labels/w3/grasp_test37 --out data/labels/w3/grasp_test41 \
    --extra-views 5 --workers 2 > out/logs/grasp_test41.log 2>&1 || exit 1
OMP_NUM_THREADS=2 .venv/bin/vglb train --task grasp --add-to vglb/models/selector_grasp.pt \
    --data data/labels/w3/grasp_train_xl520_g36_40 --out out/train/shipped_grown41.pt \
    --test-data data/labels/w3/grasp_test41 > out/logs/shipped_grown41.log 2>&1 || exit 1
.venv/bin/vglb evaluate --task grasp --split test --labels data/labels/w3/grasp_test41 \
    --selector out/train/shipped_grown41.pt --extra selector_3d_shipped=vglb/models/selector_grasp.pt \
    --tries 3 --workers 2 --out out/eval_grasp_test_grown41 > out/logs/eval_grasp_test_grown41.log 2>&1
echo done
