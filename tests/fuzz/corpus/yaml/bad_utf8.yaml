vtm: 1
name: badÿþbytes
