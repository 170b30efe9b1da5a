# expect: 2
# message: component big needs a type
# setup: python3 -c "print('  big: &big {' + ', '.join('k%d: 1' % i for i in range(200000)) + '}' + chr(10) + '  copy: {<<: *big}')" >> merge_big.yaml
# timeout: 30
# Merging a mapping of 200,000 keys into a small one: linear (an index), not 200,000 squared.
vtm: 1
name: merge_big
components:
