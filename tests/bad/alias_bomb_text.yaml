# expect: 2
# message: YAML expands to more than 64 MiB of text (through aliases?)
# at: 10:390
# setup: python3 -c "print('  - &big \"' + 'x' * (1 << 20) + '\"' + chr(10) + '  - [' + ', '.join(['*big'] * 100) + ']')" >> alias_bomb_text.yaml
# A few aliases of one long scalar: few nodes, much text (100 MiB here).
vtm: 1
name: alias_bomb_text
description:
