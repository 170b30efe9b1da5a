vtm: 1
name: with_include
include: [include_media.yaml]
components:
  heater: {type: heat_source, node: wall, Q: "100 W"}
