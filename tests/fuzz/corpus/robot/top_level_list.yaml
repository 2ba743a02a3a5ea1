# expect: (file)
- name
- chassis
