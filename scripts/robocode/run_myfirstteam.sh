#!/usr/bin/env bash
# Run sampleteam.MyFirstTeam vs sampleteam.MyFirstTeam in real Robocode 1.9.3.9 (headless, Java 17) and
# record every round's decided turn and winner with RecordRounds.java (public control API).
#
# Usage: run_myfirstteam.sh [N_BATTLES=4] [ROUNDS_PER_BATTLE=100] [OUT_JSON=docs/validation/robocode_myfirstteam.json]
# Env:   CPU_CONSTANT_NS=50000000  per-turn robot CPU allowance written to $WD/config/robocode.properties
#        EXTRAS_OUT=path  also write per-round diagnostics (JSON lines)
#        ROUND0_OUT=path  also write a per-turn log of round 0 of battle 0 (seed 1), ROUND0_TURNS turns (300)
#        FIRST_SEED=1     battle i uses -DRANDOMSEED=FIRST_SEED+i
#        WD=...           Robocode working dir (default $HOME/.local/share/robocode/1.9.3.9)
# Needs: apt-get install robocode (jars in /usr/share/java, data in /usr/share/games/robocode), a JDK (javac).
set -euo pipefail

N_BATTLES=${1:-4}
ROUNDS=${2:-100}
OUT_JSON=${3:-docs/validation/robocode_myfirstteam.json}
FIRST_SEED=${FIRST_SEED:-1}
ROUND0_TURNS=${ROUND0_TURNS:-300}
WD=${WD:-$HOME/.local/share/robocode/1.9.3.9}
JAR=/usr/share/java/robocode.jar
SRC_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
OUT_JSON=$(realpath -m "$OUT_JSON")
if [[ -n "${ROUND0_OUT:-}" ]]; then ROUND0_OUT=$(realpath -m "$ROUND0_OUT"); mkdir -p "$(dirname "$ROUND0_OUT")"; fi
mkdir -p "$(dirname "$OUT_JSON")"

# 1. Robocode working dir (the Debian launcher's layout), created once from the packaged data.
if [[ ! -d "$WD/robots/sampleteam" ]]; then
  mkdir -p "$WD"
  cp -r /usr/share/games/robocode/. "$WD/"
  chmod -R u+w "$WD"
fi
mkdir -p "$WD/battles" "$WD/config"
# Per-turn CPU allowance: Robocode measures robocode.cpu.constant (~3 ms here) on its first run; on a busy
# 2-core machine robots then skip turns ("has skipped too many turns"), which makes rounds timing dependent.
# Use 50 ms (as for the reference traces) unless CPU_CONSTANT_NS says otherwise.
CPU_CONSTANT_NS=${CPU_CONSTANT_NS:-50000000}
PROPS="$WD/config/robocode.properties"
touch "$PROPS"
if grep -q '^robocode.cpu.constant=' "$PROPS"; then
  sed -i "s/^robocode.cpu.constant=.*/robocode.cpu.constant=$CPU_CONSTANT_NS/" "$PROPS"
else
  echo "robocode.cpu.constant=$CPU_CONSTANT_NS" >> "$PROPS"
fi

# 2. Compile the recorder.
WORK=$(mktemp -d "${TMPDIR:-/tmp}/rr.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
javac -nowarn -cp "$JAR" -d "$WORK/classes" "$SRC_DIR/RecordRounds.java"

JAVA_OPTS=(-Xmx512M -Djava.awt.headless=true
  --add-opens java.base/sun.net.www.protocol.jar=ALL-UNNAMED --add-opens java.base/java.lang.reflect=ALL-UNNAMED
  --add-opens java.desktop/javax.swing.text=ALL-UNNAMED --add-opens java.desktop/sun.awt=ALL-UNNAMED
  --add-opens java.base/java.lang=ALL-UNNAMED --add-opens java.base/java.util=ALL-UNNAMED
  -Dsun.io.useCanonCaches=false -DNOSECURITY=true -DWORKINGDIRECTORY="$WD")

# 3. One battle file and one JVM per seed (RANDOMSEED is read once per JVM).
SEEDS=()
T0=$(date +%s)
for ((i = 0; i < N_BATTLES; i++)); do
  seed=$((FIRST_SEED + i))
  SEEDS+=("$seed")
  bf="$WD/battles/myfirstteam_seed${seed}.battle"
  cat > "$bf" <<EOF
#Battle Properties
robocode.battleField.width=800
robocode.battleField.height=600
robocode.battle.numRounds=$ROUNDS
robocode.battle.gunCoolingRate=0.1
robocode.battle.rules.inactivityTime=450
robocode.battle.hideEnemyNames=false
robocode.battle.selectedRobots=sampleteam.MyFirstTeam,sampleteam.MyFirstTeam
EOF
  extra=()
  if [[ $i -eq 0 && -n "${ROUND0_OUT:-}" ]]; then extra=("$ROUND0_OUT" "$ROUND0_TURNS"); fi
  echo "== battle $i seed $seed ($ROUNDS rounds)" >&2
  java "${JAVA_OPTS[@]}" -DRANDOMSEED="$seed" -cp "$JAR:$WORK/classes" RecordRounds \
    "$bf" "$i" "$WORK/rounds_$i.jsonl" "$WORK/extras_$i.jsonl" "${extra[@]}" \
    > "$WORK/log_$i.txt" 2>&1 || { cat "$WORK/log_$i.txt" >&2; exit 1; }
  grep -v '^\s*$' "$WORK/log_$i.txt" | grep -Ev '^(Loading|Preparing|Round|Let the games)' | tail -n 40 >&2 || true
  got=$(wc -l < "$WORK/rounds_$i.jsonl")
  [[ $got -eq $ROUNDS ]] || { echo "battle $i: expected $ROUNDS rounds, got $got" >&2; exit 1; }
done
T1=$(date +%s)

# 4. Assemble the JSON: {"engine", "field", "seeds", "rounds": [...]}.
mkdir -p "$(dirname "$OUT_JSON")"
{
  printf '{"engine": "robocode 1.9.3.9", "field": [800, 600], "seeds": [%s], "rounds": [\n' "$(IFS=,; echo "${SEEDS[*]}" | sed 's/,/, /g')"
  for ((i = 0; i < N_BATTLES; i++)); do cat "$WORK/rounds_$i.jsonl"; done | sed '$!s/$/,/'
  printf ']}\n'
} > "$OUT_JSON"
if [[ -n "${EXTRAS_OUT:-}" ]]; then
  for ((i = 0; i < N_BATTLES; i++)); do cat "$WORK/extras_$i.jsonl"; done > "$EXTRAS_OUT"
fi
echo "wrote $OUT_JSON ($((N_BATTLES * ROUNDS)) rounds, $((T1 - T0)) s)" >&2
