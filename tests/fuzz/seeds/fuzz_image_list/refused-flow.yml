%YAML:1.0
imagelist: [a.jpg, b.jpg]
