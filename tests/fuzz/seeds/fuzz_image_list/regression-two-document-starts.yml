%YAML:1.0
---
---
image:
   - t