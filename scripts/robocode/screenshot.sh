#!/usr/bin/env bash
# Robocode 1.9.3.9's window under Xvfb, with an exported PAL team in battle, as a PNG (docs/robocode.md).
#
# Usage: screenshot.sh TEAM_JAR OUT_PNG [OPPONENT=sampleteam.MyFirstTeam] [SECONDS=25]
# Needs: apt-get install robocode default-jdk-headless xvfb imagemagick (import)
set -euo pipefail
JAR=$(realpath "$1"); OUT=$(realpath -m "$2"); OPPONENT=${3:-sampleteam.MyFirstTeam}; WAIT=${4:-25}
WD=$(mktemp -d "${TMPDIR:-/tmp}/robocode_gui.XXXXXX")
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$WD"' EXIT
cp -r /usr/share/games/robocode/battles /usr/share/games/robocode/config /usr/share/games/robocode/robots "$WD/"
chmod -R u+w "$WD"
echo "robocode.cpu.constant=50000000" >> "$WD/config/robocode.properties"
cp "$JAR" "$WD/robots/"
TEAM="paltorch.PalTeam $(unzip -p "$JAR" paltorch/PalTeam.team | sed -n 's/^team.version=//p')"
cat > "$WD/battles/pal.battle" <<BATTLE
robocode.battleField.width=800
robocode.battleField.height=600
robocode.battle.numRounds=10
robocode.battle.gunCoolingRate=0.1
robocode.battle.rules.inactivityTime=450
robocode.battle.selectedRobots=$TEAM,$OPPONENT
BATTLE
DISPLAY_NUM=:$((90 + RANDOM % 9))
Xvfb "$DISPLAY_NUM" -screen 0 1100x800x24 >/dev/null 2>&1 &
sleep 2
cd "$WD"
DISPLAY=$DISPLAY_NUM java -Xmx512M \
  --add-opens java.base/sun.net.www.protocol.jar=ALL-UNNAMED --add-opens java.base/java.lang.reflect=ALL-UNNAMED \
  --add-opens java.desktop/javax.swing.text=ALL-UNNAMED --add-opens java.desktop/sun.awt=ALL-UNNAMED \
  --add-opens java.base/java.lang=ALL-UNNAMED --add-opens java.base/java.util=ALL-UNNAMED \
  -Dsun.io.useCanonCaches=false -DNOSECURITY=true -DWORKINGDIRECTORY="$WD" \
  -cp /usr/share/java/robocode.jar robocode.Robocode -battle "$WD/battles/pal.battle" -tps 30 >"$WD/robocode.log" 2>&1 &
sleep "$WAIT"
DISPLAY=$DISPLAY_NUM import -window root "$OUT"
echo "wrote $OUT (team $TEAM against $OPPONENT)"
