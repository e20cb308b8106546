<?xml version="1.0"?>
<opencv_storage>
<imagelist>
"leftpg"
"right01.jpg"
"left02.jpg"
"rig	ht02.jpg"
</imagelist>
</opencv_storage>
