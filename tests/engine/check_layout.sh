#!/bin/sh
# The engine's dependency direction (engine/CMakeLists.txt): expr/ <- core <- scenario/.
# The poisoned nlohmann/json.hpp stops a core file that reaches the JSON library; this check
# catches the rest: a core or expr/ file including a scenario/ header (even one without JSON),
# and expr/ including anything of the engine outside expr/.
# Usage: check_layout.sh SOURCE_DIR
cd "$1" || exit 2
bad=0
for f in engine/*.h engine/*.cc engine/expr/*.h engine/expr/*.cc; do
  if grep -n '#include "engine/scenario/' "$f"; then
    echo "$f: the core and expr/ must not include engine/scenario/"
    bad=1
  fi
done
for f in engine/expr/*.h engine/expr/*.cc; do
  if grep -n '#include "engine/' "$f" | grep -v '#include "engine/expr/'; then
    echo "$f: expr/ must include only engine/expr/"
    bad=1
  fi
done
[ "$bad" = 0 ] && echo "engine layout: expr/ <- core <- scenario/ holds"
exit $bad
