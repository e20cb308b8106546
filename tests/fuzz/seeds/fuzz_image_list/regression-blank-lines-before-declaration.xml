

<?xml version="1.0"?>
<opencv_storage>
<imagelist>
"lpg"
"right01.jpg"
"left02.jpg"
"right02.g"
</imagelist>
</opencv_storage>
