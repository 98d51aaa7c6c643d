#!/usr/bin/env bash
# cartomatic_walls_smoke (issue 15 §5): `cartomatic walls` on the hospital
# section of the reference data. The data folder is $CARTOMATIC_DATA when set,
# else the configured one (argument 2); without the map the test is skipped
# (exit 77, CTest SKIP_RETURN_CODE) with the path it looked for.
#   walls_smoke.sh CARTOMATIC CONFIGURED_DATA_DIR OUT_DIR
set -u
cartomatic=$1
data=${CARTOMATIC_DATA:-$2}
out=$3
map="$data/maps/hospital_section.yaml"
if [[ ! -f $map ]]; then
  echo "SKIP: no reference map at $map (set CARTOMATIC_DATA to the folder of ../shared/data)"
  exit 77
fi
exec "$cartomatic" walls "$map" --out "$out"
