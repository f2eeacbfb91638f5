for v in "$@"; do echo "RDAMP=$v"; RDAMP=$v PYTHONPATH=${ROOT:-$PWD} ${PY:-python3} $(dirname "$0")/par500.py '{"threads": 1}' 0 1 2 3; done
