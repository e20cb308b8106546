%YAML:1.0
---
imagelist:
   - left - left01left01.jpg
   -  0