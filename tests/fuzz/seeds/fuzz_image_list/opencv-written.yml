%YAML:1.0
---
imagelist:
   - left01.jpg
   - "right 01.jpg"
