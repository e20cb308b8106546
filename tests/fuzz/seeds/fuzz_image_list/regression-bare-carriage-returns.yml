%YAML:1.0
---
image:
   - left                                                      -$left0</1