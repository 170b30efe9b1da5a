vtm: 1
include: include_loop.yaml
