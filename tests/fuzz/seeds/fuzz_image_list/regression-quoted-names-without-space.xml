<?xml version="1.0"?>
<opencv_storage>
<imagelist>
"lpg"
"right01.jpg""right02.jpg"
</imagelist>
</opencv_storage>
