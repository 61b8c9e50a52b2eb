// An organ's lobe (mm): the ellipsoid of half-axes 40 x 25 x 16 mm, held by its skin below
// z = -8 mm, the Physical Surface "held" that the baker pins. Meshed by gmsh 4.8.4:
// `gmsh -3 organ.geo -o organ.msh`. The plane z = -8 mm splits it into two volumes meshed as
// one, so that the held skin is a surface of its own. The mesh size (12 mm) keeps the
// mesh small for the firmware's 1 kHz tick, and its lightest node heavy enough for a stable
// coupling there (`bake --rate 1000` prints the ceiling).
SetFactory("OpenCASCADE");
Geometry.OCCBoundsUseStl = 1;
Sphere(1) = {0, 0, 0, 1};
Dilate {{0, 0, 0}, {40, 25, 16}} { Volume{1}; }
Rectangle(10) = {-50, -50, -8, 100, 100};
BooleanFragments{ Volume{1}; Delete; }{ Surface{10}; Delete; }
eps = 0.5;
plane() = Surface In BoundingBox{-100, -100, -8 - eps, 100, 100, -8 + eps};
cut() = Surface In BoundingBox{-45, -30, -8 - eps, 45, 30, -8 + eps};
outside() = plane();
outside() -= cut();
Recursive Delete { Surface{outside()}; }
held() = Surface In BoundingBox{-100, -100, -100, 100, 100, -8 + eps};
held() -= cut();
Physical Surface("held") = {held()};
Physical Volume("organ") = {Volume{:}};
Mesh.CharacteristicLengthMin = 12;
Mesh.CharacteristicLengthMax = 12;
Mesh.Optimize = 1;
Mesh.MshFileVersion = 4.1;
