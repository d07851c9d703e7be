#!/usr/bin/env bash
# Run sampleteam.MyFirstTeam vs sampleteam.MyFirstTeam (800x600, gun cooling 0.1, inactivity 450) in real
# Robocode 1.9.3.9 (headless, Java 17) and record per-round details with RecordDetails.java (control API):
# decided turn, winner, leader deaths, shots, enemy/friendly hits, bullet-bullet hits, inactivity zaps, skipped turns.
#
# Usage: run_details.sh [ROUNDS_PER_BATTLE=100] [OUT_JSON=docs/validation/robocode_myfirstteam_details.json] [SEED...]
#        (default seeds: 11 12; one battle = one JVM per seed, since RANDOMSEED is read once per JVM)
# Env:   CPU_CONSTANT_NS=50000000  per-turn robot CPU allowance written to $WD/config/robocode.properties
#        WD=...  Robocode working dir (default $HOME/.local/share/robocode/details-1.9.3.9, separate from the one
#                run_myfirstteam.sh uses so both can run at once)
#        FIRE_ROBOT=1 FIRE_MAX_TURN=200 FIRE_ROUNDS=3  also record the fire turns of FIRE_ROBOT in the first
#                FIRE_ROUNDS rounds of the first battle (top-level key "fire_turns" of the JSON)
# Needs: apt-get install robocode (jars in /usr/share/java, data in /usr/share/games/robocode), a JDK (javac).
set -euo pipefail

ROUNDS=${1:-100}
OUT_JSON=${2:-docs/validation/robocode_myfirstteam_details.json}
shift $(( $# >= 2 ? 2 : $# ))
SEEDS=("$@")
[[ ${#SEEDS[@]} -gt 0 ]] || SEEDS=(11 12)
WD=${WD:-$HOME/.local/share/robocode/details-1.9.3.9}
FIRE_ROBOT=${FIRE_ROBOT:-1}; FIRE_MAX_TURN=${FIRE_MAX_TURN:-200}; FIRE_ROUNDS=${FIRE_ROUNDS:-3}
JAR=/usr/share/java/robocode.jar
SRC_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
OUT_JSON=$(realpath -m "$OUT_JSON")
mkdir -p "$(dirname "$OUT_JSON")"

# 1. Working dir (Debian layout), created once from the packaged data.
if [[ ! -d "$WD/robots/sampleteam" ]]; then
  mkdir -p "$WD"
  cp -r /usr/share/games/robocode/. "$WD/"
  chmod -R u+w "$WD"
fi
mkdir -p "$WD/battles" "$WD/config"
CPU_CONSTANT_NS=${CPU_CONSTANT_NS:-50000000}
PROPS="$WD/config/robocode.properties"
touch "$PROPS"
if grep -q '^robocode.cpu.constant=' "$PROPS"; then
  sed -i "s/^robocode.cpu.constant=.*/robocode.cpu.constant=$CPU_CONSTANT_NS/" "$PROPS"
else
  echo "robocode.cpu.constant=$CPU_CONSTANT_NS" >> "$PROPS"
fi

# 2. Compile.
WORK=$(mktemp -d "${TMPDIR:-/tmp}/rd.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
javac -nowarn -cp "$JAR" -d "$WORK/classes" "$SRC_DIR/RecordDetails.java"

JAVA_OPTS=(-Xmx512M -Djava.awt.headless=true
  --add-opens java.base/sun.net.www.protocol.jar=ALL-UNNAMED --add-opens java.base/java.lang.reflect=ALL-UNNAMED
  --add-opens java.desktop/javax.swing.text=ALL-UNNAMED --add-opens java.desktop/sun.awt=ALL-UNNAMED
  --add-opens java.base/java.lang=ALL-UNNAMED --add-opens java.base/java.util=ALL-UNNAMED
  -Dsun.io.useCanonCaches=false -DNOSECURITY=true -DWORKINGDIRECTORY="$WD")

# 3. One battle per seed.
T0=$(date +%s)
for ((i = 0; i < ${#SEEDS[@]}; i++)); do
  seed=${SEEDS[$i]}
  bf="$WD/battles/myfirstteam_details_seed${seed}.battle"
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
  if [[ $i -eq 0 ]]; then extra=("$WORK/fire.jsonl" "$FIRE_ROBOT" "$FIRE_MAX_TURN" "$FIRE_ROUNDS"); fi
  echo "== battle $i seed $seed ($ROUNDS rounds)" >&2
  java "${JAVA_OPTS[@]}" -DRANDOMSEED="$seed" -cp "$JAR:$WORK/classes" RecordDetails \
    "$bf" "$i" "$WORK/rounds_$i.jsonl" "${extra[@]}" > "$WORK/log_$i.txt" 2>&1 || { cat "$WORK/log_$i.txt" >&2; exit 1; }
  grep -v '^\s*$' "$WORK/log_$i.txt" | grep -Ev '^(Loading|Preparing|Round|Let the games)' | tail -n 40 >&2 || true
  got=$(wc -l < "$WORK/rounds_$i.jsonl")
  [[ $got -eq $ROUNDS ]] || { echo "battle $i: expected $ROUNDS rounds, got $got" >&2; exit 1; }
done
T1=$(date +%s)

# 4. Assemble {"engine", "field", "seeds", "fire_turns", "rounds": [...]}.
{
  printf '{"engine": "robocode 1.9.3.9", "field": [800, 600], "seeds": [%s],\n' "$(IFS=,; echo "${SEEDS[*]}" | sed 's/,/, /g')"
  printf '"fire_turns": [\n'; sed '$!s/$/,/' "$WORK/fire.jsonl"; printf '],\n'
  printf '"rounds": [\n'
  for ((i = 0; i < ${#SEEDS[@]}; i++)); do cat "$WORK/rounds_$i.jsonl"; done | sed '$!s/$/,/'
  printf ']}\n'
} > "$OUT_JSON"
python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$OUT_JSON" 2>/dev/null || echo "warning: $OUT_JSON is not valid JSON" >&2
echo "wrote $OUT_JSON ($((${#SEEDS[@]} * ROUNDS)) rounds, $((T1 - T0)) s)" >&2
