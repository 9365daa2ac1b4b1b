# Hand-made labels for ../shared/realimages/hulks/unlabelled (HULKs NAO image segmentation
# dataset, CC BY 4.0; the images themselves are not in this repository).
#
# How they were made: by hand, by looking at each 640x480 image with a 40 px grid drawn on it
# and at 2x nearest-neighbour zoomed crops of the boundary strip with a 10 px grid (python3 +
# OpenCV, under /tmp); every number below was read off those views by eye. No detector, colour
# rule or mask was used to place them.
#
# boundary: the carpet's far edge (where the green ends), as [x, row] points, left to right,
#   linear between them. Where something standing on the field (robot, goal post, person, board)
#   hides the edge, the line goes straight across behind it, as the mask rule bridges
#   (README "Ground truth"). Columns outside the first..last x are not scored (hidden edge at the
#   image's side, e.g. behind a close robot). Row 0: the field reaches above the image's top.
#   "none": no field in the image.
# robots: box [x_min, y_min, x_max, y_max] of the robot in the image, foot [x, row] the lowest
#   point where it touches the field, feet_visible false when the feet are hidden or unsure.
# others: boxes of other things standing on the field (people's legs, goal posts, boards): a
#   detection there is neither a hit nor a false obstacle.
# Revision (issue 17, second pass): three boundaries were checked against the pixels and moved
#   (00189, 00285, 00341, old values kept beside them). How: the RGB values of every 16th column
#   were printed over the labelled rows (python3, under /tmp) and the first row from the top
#   starting 6 rows of carpet green (G at least 20 above R and B) was read off; where that row
#   and the zoomed crops agreed on a visible carpet edge and the old line lay more than 3 px
#   inside the carpet, the line was moved to it. Columns behind robots, posts and people were
#   left out of the reading and bridged as before. The other seven boundaries agree with that
#   reading within the precision below, or the edge is too dark or shadowed to read so (00256's
#   left, 00558), and were left as they were.
# Precision: about 3 px for sharp edges and feet, about 6 px on the blurred (00326) and
#   shadowed (00558) edges and for the small far robots of 00285.
set: hulks/unlabelled
width: 640
height: 480
precision_px: 3
images:
  00189_RGB.png:
    # revised: was [[0, 80], [160, 84], [370, 82], [520, 76], [639, 74]], 3-6 px inside the carpet
    # (x 308: rows 72-78 cyan-grey wall, green from 80; the old line was at 83)
    boundary: [[0, 75], [160, 77], [340, 80], [420, 77], [520, 73], [639, 71]]
    robots:
      - {box: [40, 0, 92, 114], foot: [65, 112], feet_visible: true}
      - {box: [243, 0, 292, 94], foot: [270, 92], feet_visible: true}
      - {box: [545, 0, 639, 180], foot: [595, 178], feet_visible: true}
      - {box: [445, 15, 475, 75], foot: [460, 72], feet_visible: false, note: "far, dim, behind the goal line"}
    others:
      - [155, 0, 178, 90]    # goal posts
      - [352, 0, 372, 88]
  00253_RGB.png:
    boundary: [[0, 0], [639, 0]]
    robots:
      - {box: [0, 0, 160, 390], foot: [80, 388], feet_visible: true}
      - {box: [515, 0, 639, 385], foot: [585, 382], feet_visible: true}
      - {box: [302, 0, 338, 39], foot: [320, 37], feet_visible: true}
      - {box: [438, 0, 476, 42], foot: [458, 40], feet_visible: true}
    others:
      - [275, 0, 300, 12]    # a far robot's foot at the top
  00254_RGB.png:
    boundary: [[0, 300], [320, 299], [639, 295]]
    robots:
      - {box: [105, 230, 160, 332], foot: [130, 330], feet_visible: true}
      - {box: [140, 228, 200, 365], foot: [165, 362], feet_visible: true}
    others:
      - [0, 165, 272, 316]   # goal
      - [355, 95, 420, 308]  # person at the field's edge
      - [430, 130, 639, 302] # people behind it
  00256_RGB.png:
    boundary: [[0, 38], [200, 40], [380, 38], [639, 36]]
    robots:
      - {box: [100, 0, 165, 92], foot: [140, 90], feet_visible: true}
      - {box: [205, 0, 295, 134], foot: [255, 132], feet_visible: true}
      - {box: [460, 0, 600, 206], foot: [520, 203], feet_visible: true}
    others:
      - [185, 0, 202, 46]    # goal posts
      - [365, 0, 386, 46]
  00276_RGB.png:
    boundary: [[290, 45], [360, 42], [440, 40], [520, 38], [639, 36]]
    robots:
      - {box: [0, 0, 225, 432], foot: [110, 430], feet_visible: true}
      - {box: [160, 0, 310, 290], foot: [250, 285], feet_visible: true}
      - {box: [355, 0, 410, 108], foot: [385, 106], feet_visible: true}
      - {box: [540, 0, 605, 128], foot: [575, 125], feet_visible: true}
      - {box: [340, 10, 370, 66], foot: [355, 64], feet_visible: true}
      - {box: [605, 0, 639, 70], foot: [625, 68], feet_visible: false, note: "cut by the image's side"}
  00284_RGB.png:
    boundary: [[150, 98], [420, 106], [605, 112]]
    robots:
      - {box: [0, 0, 180, 325], foot: [60, 320], feet_visible: true}
    others:
      - [590, 0, 639, 479]   # white post right in front of the camera
      - [140, 0, 185, 105]   # a person's leg at the field's edge
      - [425, 25, 615, 112]  # advertising board on the carpet
  00285_RGB.png:
    # revised: was [[0, 263], [300, 259], [440, 261], [520, 265], [639, 273]], 5-9 px inside the
    # carpet from x 0 to 440 (x 340: row 250 is 93/119/127 grey, 252 is 110/172/106 green)
    boundary: [[0, 256], [150, 255], [300, 252], [430, 252], [480, 258], [520, 263], [560, 268], [600, 272], [639, 276]]
    robots:
      - {box: [30, 212, 66, 272], foot: [50, 270], feet_visible: true}
      - {box: [95, 215, 118, 268], foot: [105, 267], feet_visible: true}
      - {box: [112, 220, 135, 268], foot: [125, 267], feet_visible: true}
      - {box: [160, 210, 210, 318], foot: [185, 317], feet_visible: true}
      - {box: [200, 212, 230, 281], foot: [215, 280], feet_visible: true}
      - {box: [280, 220, 297, 273], foot: [288, 272], feet_visible: true}
      - {box: [590, 225, 622, 277], foot: [605, 276], feet_visible: true}
    others:
      - [45, 180, 120, 262]  # goal
      - [430, 120, 475, 265] # person at the field's edge
  00326_RGB.png:
    boundary: [[100, 62], [260, 57], [400, 56], [520, 60]]
    robots:
      - {box: [0, 0, 100, 130], foot: [60, 128], feet_visible: true}
      - {box: [510, 0, 639, 355], foot: [560, 345], feet_visible: true}
  00341_RGB.png:
    # revised: was [[0, 28], [115, 26], [300, 22], [440, 27], [520, 40], [639, 58]]: the carpet rises
    # to row 12 at x 412-436 (the old line 10-14 px below), and behind the legs and the board on the
    # right the edge is hidden: bridged straight from the last visible edge, as the mask rule does
    boundary: [[0, 28], [115, 26], [300, 21], [340, 17], [436, 12], [639, 58]]
    robots: []
    others:
      - [440, 0, 560, 50]    # a person's legs
      - [110, 0, 135, 30]    # goal post
      - [440, 0, 639, 60]    # board along the field's side
  00558_RGB.png:
    boundary: [[0, 158], [100, 143], [200, 128], [300, 113], [400, 97], [500, 83], [600, 70], [639, 65]]
    robots: []
    others:
      - [350, 0, 420, 105]   # a person's legs
      - [605, 0, 639, 140]   # a person's leg (white trousers)
