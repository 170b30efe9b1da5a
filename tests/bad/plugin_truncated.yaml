# expect: 2
# message: ram_air.so: segment 
# message: (truncated?)
# at: 8:11
# setup: head -c 4096 "$VTM_PLUGIN_PATH/ram_air.so" > ram_air.so
vtm: 1
name: truncated_plugin
plugins: [ram_air]
components:
  b: {type: thermal_mass, C: 1, T0: 300}
