# expect: 2
# message: component big needs a type
# setup: python3 -c "print('  big: &big {' + ', '.join('k%d: 1' % i for i in range(45000)) + '}' + chr(10) + '  copy: {<<: *big}')" >> merge_big.yaml
# timeout: 30
# Merging a mapping of 45,000 keys (an alias and the merge copy 180,000 nodes) into a small one: linear (an index), not 45,000 squared (2e9 comparisons).
vtm: 1
name: merge_big
components:
