%YAML:1.1
image:
   - lmf
   - m ight 
   - m igh 
   - lmf
   - m ight 
   - m  - m ~~g
   - ?m ~~h