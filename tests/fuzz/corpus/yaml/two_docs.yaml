vtm: 1
name: two
components: {}
---
vtm: 1
