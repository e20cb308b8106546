<?xml version="1.0"?>
<opencv_storage>
<imagelist>
  left01.jpg right01.jpg "a dir/left 2.png" /abs/right-2.png</imagelist>
</opencv_storage>
