// MeasureObjectPriors over ImageSets/train.txt (3712 frames) of the KITTI training labels;
// ObjectPriorsTest.DefaultsAreWhatKittiTrainGives recomputes these and prints them when they differ.
dims("Car", 0.421414, 0.479479, 1.352371, 0.085310, 0.066610, 0.115701, 14357);
dims("Cyclist", 0.542434, -0.595084, 0.567679, 0.060464, 0.257334, 0.086903, 734);
dims("Misc", 0.434662, 0.102282, 0.825564, 0.304200, 0.498873, 0.390780, 337);
dims("Pedestrian", 0.566819, -0.484981, -0.255106, 0.077341, 0.200080, 0.349369, 2207);
dims("Person_sitting", 0.244206, -0.617160, 0.020329, 0.065745, 0.119210, 0.306991, 56);
dims("Tram", 1.260446, 0.857472, 2.705667, 0.036871, 0.051608, 0.274432, 224);
dims("Truck", 1.206128, 0.955120, 2.192740, 0.117721, 0.089649, 0.229402, 488);
dims("Van", 0.772331, 0.644583, 1.625165, 0.141749, 0.090463, 0.161712, 1297);
p.box_height_ratio = 1.008158;
p.box_width_ratio = 0.993440;
p.ground_mean = {1.642179, -0.020203, 0.002178};
p.ground_std = {0.125225, 0.019863, 0.009217};
p.ground_residual = 0.028423;
