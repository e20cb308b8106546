%YAML:1.0
---
imagelist:
   - left01.jpg
 L - "right 01.jpg"
