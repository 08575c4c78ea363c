#!/usr/bin/env bash
# Chapter 5 mobile robot in MuJoCo: the push at 5 s from 0 to 6 N, three random deck drifts each.
set -euo pipefail
. "$(dirname "$0")/find_cli.sh"
obs-mujoco campaign ch05.m2 --vary push_force=0:6:4 --vary "drift_scale~uniform(0,0.1)" --samples 3 --duration 8 --out runs/campaign-ch05-push
