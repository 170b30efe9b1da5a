# expect: 2
# message: alias *nothing names no anchor
# at: 8:10
# An alias with no anchor before it.
vtm: 1
name: alias_undefined
components:
  block: *nothing
