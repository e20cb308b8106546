%YAML:1.
image:
- aaaaaaaaaaaaaaaaaaaa   - - ight 0