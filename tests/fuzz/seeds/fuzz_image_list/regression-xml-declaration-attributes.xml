<?xml version="1.0"1.?>
<opencv_storage>
<imagelist>
"leftpg"
"right01.jpg"
"left02.jpg"
"right02.jpg"
</imagelist>
</opencv_storage>
