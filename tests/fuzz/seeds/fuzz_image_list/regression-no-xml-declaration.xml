<opencv_storage>
<imagelist>
"g"
</imagelist>
</opencv_storage>
