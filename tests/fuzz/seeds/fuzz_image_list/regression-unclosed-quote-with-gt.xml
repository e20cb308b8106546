<?xml version="1.0"?>
<opencv_storage>
<imagelist>
  left01.jpg right01.jpg "a >
</opencv_storage>
