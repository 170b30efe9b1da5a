# expect: 2
# message: unknown component type '../type_name_is_a_path/p/ram_air'
# at: 14:13
# setup: mkdir -p p && ln -s "$VTM_PLUGIN_PATH/ram_air.so" p/ram_air.so
# after: ! LD_DEBUG=files "$VTM_EXE" check type_name_is_a_path.yaml 2>&1 | grep 'calling init: .*ram_air'
# A type name is an identifier: one that spells a path must not be searched
# for as a plugin (loading a shared object runs its initialisers), even where
# the path names a real plugin.
vtm: 1
name: type_path
media:
  air: {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}
components:
  x: {type: ../type_name_is_a_path/p/ram_air}
