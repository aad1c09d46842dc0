#!/usr/bin/env bash
# `bench train` of lidar training (issue 15): the 115-value MLP path of the commit before it (A,
# 0e30066) against this one (B), alternating, on 2 threads and on 1; then B on the four scenario
# files without and with the 32-ray lidar (pss_social_files.toml, pss_social_lidar.toml).
# A is built from 0e30066 in its own target dir (see train_ab.sh).
# Usage: A=<0e30066's throng> bash assets/results/bench/lidar_train.sh > assets/results/bench/lidar_train.txt
set -u
cd "$(dirname "$0")/../../.."
A=${A:?set A to the throng binary of 0e30066}
B=${B:-${CARGO_TARGET_DIR:-target}/release/throng}
for threads in 2 1; do
  for i in 1 2; do
    echo "A-t$threads $($A bench train --updates 2 --threads $threads --json)"
    echo "B-t$threads $($B bench train --updates 2 --threads $threads --json)"
  done
done
for threads in 2 1; do
  for i in 1 2; do
    for c in pss_social_files pss_social_lidar; do
      echo "B-$c-t$threads $($B bench train --updates 2 --threads $threads --config assets/configs/$c.toml --json)"
    done
  done
done
