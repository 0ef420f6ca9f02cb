nodes:
  - {name: a, executable: b}
? [description]
: x
