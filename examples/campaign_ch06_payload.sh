#!/usr/bin/env bash
# Chapter 6 flexible arm in MuJoCo: tip payload from 0.05 to 0.3 kg (3 points, 2 s each).
set -euo pipefail
. "$(dirname "$0")/find_cli.sh"
obs-mujoco campaign ch06.s3 --vary payload=0.05:0.3:3 --duration 2 --out runs/campaign-ch06-payload
