#!/usr/bin/env bash
# Hostile inputs and faults against a run directory and the config loaders, each with what must
# happen; prints the markdown table of docs/RELIABILITY.md and the counts.
# Usage: scripts/hostile_inputs.sh [path/to/aprr]   (default: target/release/aprr)
set -u
REPO=$(cd "$(dirname "$0")/.." && pwd)
B=$(realpath "${1:-$REPO/target/release/aprr}")
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
tries=0; clear=0; ok=0; panics=0; silent=0; hangs=0
EVAL="eval --agent rule --threads 1 --max-steps 20"

# row NAME EXPECT(error:KEYWORD | ok[:CHECK]) COMMAND...
# error:KEYWORD  the command must fail with a message containing KEYWORD.
# ok:CHECK       the command must succeed and the shell test CHECK must hold afterwards.
row() {
    local name=$1 expect=$2; shift 2
    tries=$((tries + 1))
    local out rc
    out=$(cd "$W" && timeout 120 "$@" 2>&1); rc=$?
    local what
    if echo "$out" | grep -q "panicked"; then what="PANIC"; panics=$((panics + 1))
    elif [ $rc -eq 124 ]; then what="HANG (killed after 120 s)"; hangs=$((hangs + 1))
    elif [[ $expect == error:* ]]; then
        if [ $rc -ne 0 ] && echo "$out" | grep -qF -- "${expect#error:}"; then
            what="clear error: $(echo "$out" | grep -F -- "${expect#error:}" | head -1 | cut -c1-150)"
            clear=$((clear + 1))
        else what="SILENT WRONG RESULT (exit $rc): $(echo "$out" | tail -1 | cut -c1-120)"; silent=$((silent + 1)); fi
    else
        local check=${expect#ok}; check=${check#:}
        if [ $rc -eq 0 ] && (cd "$W" && eval "${check:-true}"); then what="works as asked"; ok=$((ok + 1))
        else what="SILENT WRONG RESULT (exit $rc): $(echo "$out" | tail -1 | cut -c1-120)"; silent=$((silent + 1)); fi
    fi
    local all="$*"
    local shown="\`aprr ${all#"$B "}\`"
    [ "$1" = true ] && shown="(no command: a look at the directory)"
    echo "| $name | $shown | ${what//|/\\|} |"
}

lines() { wc -l < "$1" | tr -d ' '; }

echo "| fault or input | command | what happens |"
echo "|---|---|---|"
# 1. Run identity.
row "Rule* run, 4 episodes" ok:'[ $(lines r/episodes.jsonl) = 4 ]' $B $EVAL --episodes 4 --out r
row "FBE into the Rule* directory" "error:agent (\"rule\" vs \"fbe\")" $B eval --agent fbe --threads 1 --max-steps 20 --episodes 4 --out r
row "train split into the val directory" "error:split (\"val\" vs \"train\")" $B $EVAL --split train --episodes 4 --out r
row "another sim-detector threshold" "error:threshold" $B $EVAL --perception sim-detector --threshold 0.3 --episodes 4 --out r
row "missing RL checkpoint into 4 results" "error:no such RL checkpoint" $B eval --agent rl --checkpoint nowhere.safetensors --episodes 4 --out r
row "... then a table of the directory" ok:'[ $(lines r/episodes.jsonl) = 4 ]' $B table --runs r
row "--episodes 2 into 4 results" ok:'[ $(lines r/episodes.jsonl) = 4 ] && grep -q "\"episodes\": 2" r/summary.json' $B $EVAL --episodes 2 --out r
row "--force-new" ok:'[ -f r/previous-1/episodes.jsonl ] && [ $(lines r/episodes.jsonl) = 1 ]' $B $EVAL --episodes 1 --force-new --out r
cp r/run.json /dev/null 2>/dev/null
(cd "$W" && rm r/run.json)
row "results without run.json" "error:without a run manifest" $B $EVAL --episodes 1 --out r
# 2. Two writers, duplicates, kill -9.
(cd "$W" && { "$B" eval --agent rule --threads 1 --episodes 6 --out two >/dev/null 2>&1 & echo $! > pid; }); sleep 2
row "a second evaluation on a busy directory" "error:is in use by process" $B $EVAL --episodes 6 --out two
wait_for() { while kill -0 "$(cat "$W/pid")" 2>/dev/null; do sleep 1; done; }
wait_for
row "the first one finished alone" ok:'[ $(lines two/episodes.jsonl) = 6 ] && [ ! -e two/.aprr.lock ]' $B table --runs two
row "Rule* run, 2 episodes" ok:'[ $(lines dup/episodes.jsonl) = 2 ]' $B $EVAL --episodes 2 --out dup
(cd "$W" && head -1 dup/episodes.jsonl >> dup/episodes.jsonl)
row "an episode recorded twice" "error:recorded twice" $B $EVAL --episodes 2 --out dup
(cd "$W" && { "$B" eval --agent rule --threads 1 --episodes 12 --out killed >/dev/null 2>&1 & echo $! > pid; }); sleep 4
kill -9 "$(cat "$W/pid")"; sleep 1
row "kill -9 mid-run: a lock and a partial run left" ok:'[ -e killed/.aprr.lock ] && [ $(lines killed/episodes.jsonl) -lt 12 ]' true
row "resume after kill -9 (stale lock taken over)" ok:'[ $(lines killed/episodes.jsonl) = 12 ]' $B eval --agent rule --threads 1 --episodes 12 --out killed
# 3. Values that used to pass unchecked.
mk() { printf "$2" > "$W/$1"; }
mk nan_entropy.toml '[ppo]\nentropy_coef = nan\n'
row "train: entropy_coef = nan" "error:ppo.entropy_coef: is NaN" $B train --config nan_entropy.toml --out t1
mk eps.toml '[optimizer]\nadam_eps = -1.0\n'
row "train: adam_eps = -1" "error:optimizer.adam_eps: is -1" $B train --config eps.toml --out t2
mk steps0.toml 'total_env_steps = 0\n'
row "train: total_env_steps = 0" "error:total_env_steps: is 0" $B train --config steps0.toml --out t3
mk max0.toml '[task]\nmax_steps = 0\n'
row "train: task.max_steps = 0" "error:task.max_steps: is 0" $B train --config max0.toml --out t4
mk turn.toml '[planner]\nturn_deg = -30.0\n'
row "planner.turn_deg = -30" "error:planner.turn_deg\`: is -30" $B $EVAL --episodes 1 --agent-config turn.toml --out x1
mk turn0.toml '[planner]\nturn_deg = 0.0\n'
row "planner.turn_deg = 0" "error:planner.turn_deg\`: is 0" $B $EVAL --episodes 1 --agent-config turn0.toml --out x2
mk tilt.toml '[map.camera]\ntilt_deg = nan\n'
row "map.camera.tilt_deg = nan" "error:map.camera.tilt_deg\`: is NaN" $B $EVAL --episodes 1 --agent-config tilt.toml --out x3
mk depth.toml '[map]\nmax_depth_m = inf\n'
row "map.max_depth_m = inf" "error:map.max_depth_m\`: is inf" $B $EVAL --episodes 1 --agent-config depth.toml --out x4
mk vision.toml '[map]\nvision_range_cells = 0\n'
row "map.vision_range_cells = 0" "error:map.vision_range_cells\`: is 0" $B $EVAL --episodes 1 --agent-config vision.toml --out x5
mk stuck.toml 'stuck_window = 0\n'
row "stuck_window = 0" "error:stuck_window\`: is 0" $B $EVAL --episodes 1 --agent-config stuck.toml --out x6
mk goal.toml '[planner]\ngoal_radius_m = nan\n'
row "planner.goal_radius_m = nan" "error:planner.goal_radius_m\`: is NaN" $B $EVAL --episodes 1 --agent-config goal.toml --out x7
mk simtilt.toml '[camera]\ntilt_deg = 100.0\n'
row "sim camera.tilt_deg = 100" "error:camera.tilt_deg" $B $EVAL --episodes 1 --config simtilt.toml --out x8
python3 - "$W/nan.safetensors" "$REPO/models/rl_star.safetensors" <<'PY'
import struct, sys
b = bytearray(open(sys.argv[2], 'rb').read())
n = struct.unpack('<Q', b[:8])[0]
b[8 + n:12 + n] = struct.pack('<f', float('nan'))
open(sys.argv[1], 'wb').write(b)
PY
row "a checkpoint holding NaN weights" "error:the weights are not finite" $B eval --agent rl --checkpoint nan.safetensors --episodes 1 --out x9
mk loop_a.toml 'base = "loop_b.toml"\n'; mk loop_b.toml 'base = "loop_a.toml"\n'
row "a config whose base chain loops" "error:chain of \`base\` files loops" $B train --config loop_a.toml --out t5
mk nobase.toml 'base = "missing.toml"\n'
row "a config whose base is missing" "error:missing.toml" $B train --config nobase.toml --out t6
mk bins.toml 'view_azimuth_bins = 0\n'
row "sim-detector view_azimuth_bins = 0" "error:view_azimuth_bins\`: is 0" $B $EVAL --episodes 1 --perception sim-detector --detector-config bins.toml --out x10
mk oldfield.toml 'confidence_noise = 0.1\n'
row "a version-1 detector field (confidence_noise)" "error:confidence_noise" $B calibrate-detector --frames 2 --detector-config oldfield.toml
# 4. Precedence and defaults.
mk sim100.toml '[episode]\nmax_steps = 100\n'
row "eval --config with max_steps = 100" ok:'grep -q "\"max_steps\": 100" p/run.json' $B eval --agent rule --threads 1 --episodes 1 --config sim100.toml --out p
mk tiny.toml 'num_envs = 2\nrollout_steps = 4\ntotal_env_steps = 8\n[optimizer]\nminibatches = 1\n[net]\nhidden = 16\nimage_features = 16\n[task]\nmax_steps = 20\n'
row "train a tiny config" ok:'[ -f tr/checkpoint/trainer.json ]' $B train --config tiny.toml --out tr --threads 1
row "train --resume without --config" ok:'grep -q "hidden = 16" tr/config.toml && grep -q "total_env_steps = 16" tr/config.toml' $B train --out tr --resume --total-env-steps 16 --threads 1
row "RL* evaluated outside the repository" ok:'grep -q rl_star.safetensors o/run.json' $B eval --agent rl --episodes 1 --max-steps 5 --threads 1 --out o
# 5. Bounds.
row "--threads 10000" ok:'[ -f th/summary.json ]' $B eval --agent rule --max-steps 20 --episodes 1 --threads 10000 --out th
row "--episodes 1000000000000 on train" "error:at most 100000" $B $EVAL --split train --episodes 1000000000000 --out b
# 6. Episode files.
(cd "$W" && "$B" episodes --split val --save ep.jsonl >/dev/null && head -4 ep.jsonl > ep3.jsonl)
row "eval --episodes-file (3 episodes)" ok:'[ $(lines f/episodes.jsonl) = 3 ]' $B $EVAL --episodes-file ep3.jsonl --out f
(cd "$W" && { cat ep3.jsonl; sed -n 3p ep3.jsonl; } > dup.jsonl)
row "an episode file with a duplicate id" "error:dup.jsonl:5:" $B episodes --file dup.jsonl
(cd "$W" && sed '2s/"home":0,/"home":12,/' ep3.jsonl > far.jsonl)
row "an episode file with home 12 of val" "error:home 12 is out of range" $B episodes --file far.jsonl
(cd "$W" && sed -E '2s/"start":\[[^,]+,[^,]+,/"start":[-50,-50,/' ep3.jsonl > off.jsonl)
row "an episode file with a start off the grid" "error:not on the navigable grid" $B eval --agent rule --episodes-file off.jsonl --out f2
# 7. Detector data collection.
row "collect from val homes" "error:train homes only" $B collect --split val --frames 2 --out c1
row "collect --every 0" "error:every is 0" $B collect --every 0 --frames 2 --out c2
row "collect 3 frames (YOLO-seg)" ok:'[ $(ls c3/labels/train | wc -l) = 3 ] && [ -f c3/data.yaml ]' $B collect --frames 3 --threads 1 --out c3
# 8. Small ones.
row "--perception onnx without the feature" "error:--features onnx" $B eval --agent rule --perception onnx --episodes 1 --out n
row "top-level --help" ok:'true' $B --help
row "unknown agent" "error:possible values: fbe, rule, rl" $B eval --agent magic --out u
echo
echo "Tries: $tries; worked as asked: $ok; clear errors: $clear; panics: $panics; hangs: $hangs; silent wrong results: $silent."
