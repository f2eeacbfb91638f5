# STRESS SEEDS ENVSPEC... (e.g. MS_ALL=1)
st=$1; seeds=$2; shift 2
for v in "$@"; do echo "STRESS=$st $v"; env STRESS=$st $v PYTHONPATH=${ROOT:-$PWD} ${PY:-python3} $(dirname "$0")/par500.py '{"threads": 1}' $seeds; done
