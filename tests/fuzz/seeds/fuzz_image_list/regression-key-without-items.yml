%YAML:1.0
---
imagt:
   