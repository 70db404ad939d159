"""One procedural generator per object category of supplement D, plus plates, and four everyday
kinds of ours (fruit, tools, toys, cartons) that only the train-everyday split uses.

A generator draws a distinct shape from a seed: our stand-in for one ShapeNet mesh. Shapes
are in their canonical pose (x the long axis, z up, resting on z = min), metres, kilograms.

Objects as they are: each generator's docstring names the real object it stands for and its
real size, wall thickness and mass, and SOURCES gives the public page behind each number
(a number no page gave is marked "not cited" there). SIZE_RANGES bounds the canonical bounding
box and MASS_RANGES the canonical mass; a test holds every generator to both.

What the catalogue does afterwards: supplement D's augmentation draws factors x1 ~ U[0.707,
1.414] on all axes and clip(x1 * x2) on one for copies 1-4 of every mesh (vglb.objects.catalogue).
Supplement D multiplied ShapeNet meshes of arbitrary size by them; our shapes are already real, so
the catalogue moves each copy within REAL_SIZES instead (the real objects' sizes per axis, per
kind where a generator makes several, each citing SOURCES): the factor 0.707 gives the range's
smallest size, 1.414 its largest, 1 the shape as generated (catalogue.real_scale). A scaled
copy's walls keep their real thickness (Part.wall, vglb.objects.shapes), so a thin-walled
object's mass goes with its area; a solid's, with its volume. SIZE_RANGES and MASS_RANGES are of
the canonical shapes; the scaled copies' masses are reported in results/world4_sizes/sizes.md.

Masses. Thin-walled objects (bowls, cups, plates, baskets, the cap's crown) are built as walls
of their real thickness in their real material's density. Closed objects (cameras, keyboards,
bottles and cans with their contents, toys) are solid convex blocks; their density is the
cited mass of a reference product over that product's volume as this generator builds it, or
a cited mass per area, so that the block weighs what the real object weighs.

Every Part states its material (vglb.objects.materials.MATERIALS), which sets its friction.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from vglb.errors import VglbError
from vglb.objects.shapes import (WALL_ACROSS, WALL_RAYS, WALL_VERTICAL, ObjectShape, Part, box, capsule, cylinder,
                                 ellipsoid, frustum, rot)

# --- material densities (kg/m^3), from the pages in DENSITY_SOURCES --------------------------
CERAMIC = 2400.0    # porcelain 2.3-2.5 g/cm^3
STEEL = 7800.0
PLASTIC = 1040.0    # ABS, specific gravity 1.04
WOOD = 700.0        # hardwood knife handle: within 'wood 400-700' and mahogany 495-850
WILLOW = 420.0      # willow wood
WATER = 998.0
RUBBER = 1150.0     # not cited: a solid toy tyre compound (natural rubber is ~0.93-1.2 g/cm^3)

DENSITY_SOURCES = {
    "ceramic": "porcelain 2.3-2.5 g/cm^3: https://kinmels.com/product/dal-cup-gXwddS",
    "steel": "steel 7800 kg/m^3, water 998: https://enggkatta.com/density-of-common-materials-chart/",
    "plastic": "ABS specific gravity 1.04 (ASTM D792): https://www.cctprecision.com/materials/abs/",
    "wood": "wood (average) 400-700 kg/m^3: https://www.homecivil.com/densities-of-different-materials/ ; "
            "African mahogany 495-850, willow 420: "
            "https://engineeringdiscoveries.com/density-of-construction-materials-in-kg-m3-and-ib-ft3/",
    "rubber": "not cited",
}

# Where each category's real numbers come from (the docstrings quote them).
SOURCES: dict[str, dict[str, str]] = {
    "camera": {
        "Sony a6000 mirrorless body 4.8 x 2.9 x 1.9 in (120 x 67 x 45 mm), 12.1 oz (344 g)":
            "https://dslrcamerasearch.com/sony-alpha-a6000-review/",
        "a6000 with 16-50 mm kit lens, battery and strap ~475 g":
            "https://www.pulse.com.gh/articles/lifestyle/review-sony-a6000-express-dont-think-just-buy-2024080117561259698",
        "compact cameras 4-8 oz (113-227 g), DSLRs 14-32 oz (397-907 g)":
            "https://www.dawnkishphotography.com/how-much-does-a-digital-camera-weigh/",
        "entry DSLR body of 'engineering plastic' on a steel chassis (Canon 1000D)":
            "https://www.dpreview.com/reviews/canoneos1000d/4",
        "Canon EOS 2000D 129.0 x 101.3 x 77.6 mm, 475 g": "not cited (Canon's spec; not found in the corpora)",
        "kit-lens diameter/length and density": "not cited",
    },
    "cap": {
        "baseball caps weigh 2-4 oz (57-113 g)": "https://batflipsports.com/?p=24",
        "crown height: low profile 2-3 in, mid 3-4 in, high > 4 in":
            "https://upperparkclothing.com/blogs/blog/get-to-know-your-hat-profile-hat-sizes-from-low-to-high",
        "brim (visor) length 6.5-8 cm; plastic insert sandwiched in fabric":
            "https://legendary11.com/blogs/view/35788/baseball-caps-brim-formation-and-profile-engineering",
        "modern visor ~3 in": "http://idealcapco.com/1930s-Wool-Flannel.html",
        "visor insert (middle layer) 1.5-2 mm plastic":
            "https://www.raff.com.tr/blogdetails/police-hat-how-should-be-to-technical-specifications/",
        "head sizes 52-64 cm, one size 54-62 cm":
            "https://eng.kakprosto.ru/how-256592-how-to-choose-the-right-baseball-cap",
        "cap fabric 150-200 gsm (medium) to 200+ (heavy)":
            "https://trybuy.in/blogs/trybuy/what-is-the-weight-thickness-of-the-cotton-fabric",
        "top button where the panels converge": "https://mariyaplastics.com/cap-plastic-parts.html",
        "crown fabric thickness 1-2 mm, button size, opening length/breadth 1.1-1.25": "not cited",
    },
    "basket": {
        "small willow basket 24 cm across x 10 cm high":
            "https://www.garden-objects.com/collections/french-willow-baskets/products/french-willow-basket-small",
        "willow box basket 8.5 x 8.25 x 7.5 in (22 x 21 x 19 cm)":
            "http://janejennifer.co.uk/baskets/photos/id/square_box_basket_with_lid/",
        "willow needlework basket 12 x 7.5 x 4.5 in (30 x 19 x 11 cm)":
            "https://largercross.com/collections/baskets/products/french-wicker-needlework-basket",
        "willow wood 420 kg/m^3": DENSITY_SOURCES["wood"],
        "weave thickness 6-10 mm, weave fill 0.7, basket mass": "not cited",
    },
    "keyboard": {
        "full-size (100%) keyboards 440-470 mm wide":
            "https://www.vswizard.com/wiki/keyboard-type-based-on-dimensions",
        "full-size at least 17 in (43 cm) wide, ~6 in (15 cm) or more deep":
            "https://easytechjunkie.com/what-is-full-size-keyboard.htm",
        "Apple Magic Keyboard 279 x 114.9 x 10.9 mm, 231 g; with keypad 419 mm, 390 g":
            "https://en.wikipedia.org/wiki/Magic_Keyboard_(Mac)",
        "Corsair K68 mechanical 455 x 170 x 39 mm, 1410 g": "https://www.modding.fr/test-clavier-corsair-k68/3",
        "ABS case": "https://techspotal.pages.dev/posts/anatomy-of-a-keyboard",
    },
    "earphone": {
        "over-ear drivers 40-50 mm": "https://infinitelexicon.com/overear",
        "Audio-Technica ATH-M50xBT 310 g": "https://hieuthuhai.site/home-theater/audio-technica-m50xbt-headphones-news",
        "Sony MDR-7506 230 g": "not cited (the search result titled it, no page stated it)",
        "headband span, arch height, ear-cup depth": "not cited",
    },
    "bottle": {
        "500 ml PET water bottle 23.5 cm tall (with cap) x 7.0 cm; 500 ml glass 26.4 x 7.6 cm, 380-420 g empty":
            "https://www.glasscraftbottle.com/glass-insights/sizeguides/1683.html",
        "500 ml glass bottle 380-420 g empty": "https://www.glasscraftbottle.com/glass-insights/sizeguides/2329.html",
        "16 oz PET bottle 19 g": "https://responsivedesigntool.com/qa/what-is-the-weight-of-a-plastic-bottle.html",
        "750 ml wine bottle 29-30 cm x 7.3-7.6 cm, 500-600 g empty":
            "https://eatsip365.com/standard-750-ml-bottle-dimensions-guide",
        "wine bottle neck ~3.5 in long, ~0.75 in across; 1.25-1.6 kg full":
            "https://brewqueen.com/how-tall-is-a-750ml-wine-bottle/",
        "PET neck finishes 25, 28, 35 mm":
            "http://www.marutoys.com/article-drink-bottle-common-caliber-specification-1018.html",
    },
    "bowl": {
        "cereal bowl 5.75-7 in (14.6-17.8 cm) across": "https://doughnutlounge.com/what-size-is-a-standard-cereal-bowl",
        "rice bowl 10-12 cm x 5-6 cm deep; soup bowl 15-18 cm x 8-10 cm":
            "https://sunyoupro.com/news/industry_news/sunyou321987654.html",
        "rice bowl 12 x 6 cm":
            "https://www.zakkasine.com/en-de/products/the-i-rice-bowl-singaku-arita-shimizu-masuko-seto",
        "stoneware bowl 4.5 in wide x 3.5 in tall weighs 17 oz (482 g)":
            "https://www.brambledragon.com/product/rich-side-dish-ceramic-bowl/",
        "foot ring: a circular band of clay supporting the vessel": "https://gotheborg.com/glossary/ringfoot.shtml",
        "machine-made ware has only shallow foot rings":
            "https://digitalfire.com/4sight/glossary/glossary_foot_ring.html",
        "ware wall thickness 2.5 mm (porcelain) to 1/4 in (6.4 mm, mass-produced)":
            "http://potters.org/subject76833.htm ; "
            "https://supportyourlocalpotter.blogspot.com/2009/10/myth-busted.html",
        "foot ring height 5-10 mm, bowl mass range": "not cited",
    },
    "cup": {
        "mug height 3.5-4.5 in (9-11.5 cm), rim diameter 3-3.5 in (7.5-9 cm)":
            "https://hotchickalatte.com/how-big-is-a-regular-coffee-mug",
        "porcelain mug 250-400 g, stoneware 494-685 g; 8 oz mug 2.75 x 3.15 in":
            "https://www.measuringknowhow.com/how-much-does-a-coffee-mug-weigh/",
        "mass-produced 12 oz mug: 1/4 in walls, 1/8 in at the rim, 1 lb; handmade 3/16 in":
            "https://supportyourlocalpotter.blogspot.com/2009/10/myth-busted.html",
        "porcelain mug wall 2.5 mm, 80 mm inside": "http://potters.org/subject76833.htm",
        "handle size": "not cited",
    },
    "can": {
        "12 oz (355 ml) can is 211 x 413: 2 11/16 in (68 mm) x 4 13/16 in (122 mm)":
            "https://engineering-dictionary.com/index.php?definition=767",
        "12 fl oz (355 ml) Coke can 4.83 in (12.27 cm) tall": "https://charitylook.com/measurements-of-a-coke-can",
        "empty 12 oz aluminium can 15 g":
            "https://www.cgcreativeshop.com/chi-sono/digital-graphics/2462-drink-aluminum-cans-3d-objects-download.html",
        "500 ml can 66.1 x 168 mm, 17-20 g":
            "https://www.yorkshire-escapes.com/post/24502",
        "food cans (Can Manufacturers Institute): 8Z short 2 11/16 x 3 in, 7.93 fl oz ... "
        "#303 3 3/16 x 4 3/8 in, 16.88 fl oz":
            "http://bbs.cortex-media.info/tilde.pink/0/~bencollver/recipes/ascii/misc/hints/recipe86.txt",
        "empty food-can mass ~50 g; contents density 1.0": "not cited",
    },
    "bus": {
        "city bus typically 11530 x 2500 x 3040 mm; 10-12 m":
            "https://us.ok.com/ask/what-is-the-standard-size-of-a-bus",
        "UK bus width 2.55 m; double-deckers up to ~4.4-4.5 m tall":
            "https://shunauto.com/article/how-long-is-a-bus-uk",
        "double-deck coaches 4.38 m high": "https://citizendailypost.com/faq/how-long-is-a-double-decker-bus-uk",
        "1:50 is popular for die-cast buses": "https://en.m.wikipedia.org/wiki/1:50_scale",
        "1:76 Neoplan double-decker toy L122 D33 H50 mm": "https://muuseo.com/shinyabus/items/792",
        "1:64 die-cast city bus 6 in long":
            "https://ogrforum.ogaugerr.com/topic/diecast-model-of-a-typical-city-transit-bus-in-1-64-scale",
        "die-cast London buses 65 g and 74 g": "https://pjtoycar.blogspot.com/2008/12/matchbox-london-bus.html",
        "toy wheels: rubber tyres, later hard plastic": "https://wikisum.wiki/wiki/Mebetoys",
        "bus tyre 295/80R22.5 (1.04 m), shell mass per area": "not cited",
    },
    "car": {
        "1:43 models 10-13 cm long": "https://en.wikipedia.org/wiki/1:43_scale",
        "1/24: 6.5-8 in (16-20 cm); 1/43: 8-12 cm; 1/64: 6-7.5 cm": "https://modeltoycars.com/size-does-matter/",
        "1:64 Hot Wheels 73.6 mm long, 41 g": "https://minicar-review.blog.jp/archives/11974",
        "toy cars 1-2 oz (24-40 g)": "https://toyzschool.com/how-much-does-a-toy-car-weigh-hot-wheels-matchbox/",
        "toy wheels: rubber tyres, later hard plastic": "https://wikisum.wiki/wiki/Mebetoys",
        "real car 3.8-4.8 x 1.7-1.9 x 1.4-1.65 m, wheel radius 0.30-0.34 m": "not cited",
    },
    "knife": {
        "utility knife blade 4-7 in (10-18 cm)": "https://dedyriyadi0.blogspot.com/2017/11",
        "chef's knife blade typically 8 in (20 cm) x 1.5 in (3.8 cm); 6-14 in":
            "https://knivescombined.com/collections/chefs-knife",
        "European chef's knife 20 cm x 4 cm, as slender as 2 cm": "https://everything.explained.today/chef_knife",
        "steel blade, wooden handle most common": "https://en.wikipedia.org/wiki/Kitchen_knife",
        "TPE (plastic) handles": "https://visualfoodie.com/what-makes-the-victorinox-knife-a-classic",
        "spine thickness, handle size, knife mass": "not cited",
    },
    "plate": {
        "dinner plates 24-28 cm; deep plates 20-22.5 cm x 4-5 cm":
            "https://sunyoupro.com/news/industry_news/sunyou321987654.html",
        "typical dinner plate 25 cm, 27 cm common":
            "https://thelivingstyles.co.nz/blogs/dinnerware-guidelines/what-is-the-correct-size-dinner-plate",
        "lunch plates 9 in (23 cm), dinner plates 10-12 in":
            "https://izakayachuji.com/dinner/average-size-of-dinner-plate.html",
        "10 in porcelain dinner plate 450-700 g":
            "https://www.lovinghomecollection.com/porcelain-dinnerware-weight-guide",
        "27 cm porcelain plate 650-800 g":
            "https://www.stallionhotelsupplies.com/"
            "stallion-porcelain-plates-are-light-weight-transluscent-highly-chip-resistent/",
        "dinner plate 10 1/2 in standard, lunch 9 in; depth typically about 1 in, up to 1 1/2 in":
            "https://hdconstructionco.com/blog/what-size-makes-a-standard-dinner-plate",
        "flat or slightly concave well; rim width varies from narrow to wide":
            "https://newinterior.ai/glossary/dinner-plate",
        "foot ring: a circular band of clay supporting the vessel; shallow on machine-made ware":
            "https://gotheborg.com/glossary/ringfoot.shtml ; "
            "https://digitalfire.com/4sight/glossary/glossary_foot_ring.html",
        "wall 4-5.5 mm, lip width 15-25 % of the radius rising 4-10 deg, cavetto, foot ring 3-6 mm at 70-90 % "
        "of the well": "not cited",
    },
    "fruit": {
        "apples small 2.75 in 149 g, medium ~3 in 182 g, large 3.25 in 223 g":
            "https://ntro.it.com/how-heavy-is-an-apple-guide-to-apple-weight-and-variations",
        "whole apples 0.70-0.85 g/cm^3, air spaces 18-25 %":
            "https://biologyinsights.com/what-is-the-density-of-an-apple-and-why-do-they-float",
        "apple static friction angles 20 deg (galvanized steel), 26.8 deg (plywood)":
            "https://cigrjournal.org/index.php/ejounral/article/view/1124",
        "oranges small 2 3/8 in 96 g, medium 2 5/8 in 131 g, large 3 1/16 in 184 g, navel 2 7/8 in 140 g":
            "https://hannaone.com/Recipe/weightorange.html",
        "Florida orange 3 in 210 g":
            "http://fooduniversity.com/foodu/produce_c/producereference/Resources/Fruit/Citrus/Orange/PortionsYeildN.htm",
        "bananas (USDA classes) under 6 in 81 g to 9 in or more 152 g, peel on":
            "https://ntro.it.com/how-heavy-is-a-single-banana",
        "Grand Nain banana 16.99 cm long, 3.56 cm mean diameter, 139.65 g; fruit density 1.03 (0.98-1.11) g/cm^3":
            "http://hemmingter.com/essay-on/modelling-the-mass-of-banana-fruit-by-geometrical-attributes",
        "orange density, banana bend, apple stem, the flat resting spot": "not cited",
    },
    "tool": {
        "nail hammers 13-18 in long, heads 10-32 oz": "https://www.dimensionsguide.com/size-of-a-hammer/",
        "claw hammers usually 16-25 oz": "https://www.daviddarling.info/encyclopedia/C/AE_claw_hammer.html",
        "Stanley 20 oz rip claw 13 1/8 in": "http://ins-el.ru/2022/04/25/stanley-51-624-20-ounce-rip-claw-fiberglass-hammer/",
        "Phillips screwdrivers weigh 3-8 oz": "https://academyhive.biz/screwdriver-weight",
        "shafts ~3/5/6/8 mm for PH0-PH3; a 75 mm shaft":
            "http://m.chinajinrui.net/info/categories-of-screwdriver-1786014.html",
        "household adjustable wrenches 6-10 in": "https://hideal.ca/blogs/deals/unlocking-adjustable-wrench-sizing",
        "hammer head and handle sections, screwdriver handles, wrench sections": "not cited",
    },
    "toy": {
        "bath ducks: rubber or rubber-like material such as vinyl plastic":
            "http://theinfolist.com/html/ALL/s/Rubber_Duck.html",
        "bath ducks mostly PVC": "https://winenfood.com/the-materials-inside-a-modern-rubber-duck",
        "a bath duck about 10 cm wide": "https://thetreasurehunteruk.com/2012/09/14/some-guys-have-all-the-ducks/",
        "stuffed animals 4-16 oz": "https://www.stuffedanimalstorage.com/how-much-does-a-stuffed-animal-weigh/",
        "plush polar bear 19 cm, polyester fibre filling":
            "https://www.jukebox-world.de/en/Koesen-World-of-Plush-Animals/Snow-Ice/Polar-Bear-Smilla.html",
        "wooden unit block 1 3/8 x 2 3/4 x 5 1/2 in": "https://homespunstuff.com/2014/11/10/diy-wooden-unit-blocks/",
        "oak unit block 1 1/16 x 2 1/8 x 4 1/4 in": "http://woodentoy.com/html/blockinfo.html",
        "duck wall and PVC density, teddy proportions": "not cited",
    },
    "carton": {
        "shoeboxes adult 12 x 7 x 5 in, kids 10 x 6 x 4 in, boots 14 x 8 x 6 in":
            "https://www.milkandhoneyshoes.com/dimensions-of-a-shoe-box/",
        "men's shoebox 14 x 7.5 x 5 in": "https://boxprintify.com/shoe-box-dimensions",
        "empty shoebox 0.18-0.32 lb": "https://www.theshoeboxnyc.com/how-much-does-a-box-of-shoes-weigh/",
        "cereal box ~12 x 8 x 2.5 in": "https://www.dnpackaging.com/packaging/how-to-measure-cereal-box-dimensions/",
        "cereal box ~12 x 8 x 2 in holding ~12 oz": "https://jp.b83c.eu.org/item?id=37543025",
        "cartonboard 160-600 g/m^2, 300-800 um":
            "https://printpark.com/en/service/technical-information-library/cartonboard-properties",
        "shoebox board thickness, lid skirt depth": "not cited",
    },
}


def _u(rng, lo, hi):
    return float(rng.uniform(lo, hi))


def _volume(v: np.ndarray) -> float:
    from scipy.spatial import ConvexHull

    return float(ConvexHull(v).volume)


def _hull_area(v: np.ndarray) -> float:
    from scipy.spatial import ConvexHull

    return float(ConvexHull(v).area)


def shape_mass(shape: ObjectShape) -> float:
    """Mass (kg) as MuJoCo computes it: each convex piece's volume times its density."""
    return sum(_volume(p.vertices) * p.density for p in shape.parts)


def _density_for(mass: float, clouds) -> float:
    """The density that gives `clouds` (convex pieces of one material) the mass `mass`."""
    return mass / sum(_volume(v) for v in clouds)


def _cone_wall(n: int, r0: float, r1: float, z0: float, z1: float, t: float) -> list[np.ndarray]:
    """A closed conical wall of n flat convex segments: outer radius r0 at z0 and r1 at z1 (at the
    polygon's corners), thickness t measured normal to each flat segment. Neighbours share
    their end faces, so the wall is closed without overlap; t is the wall's real thickness."""
    tilt = np.arctan2(r1 - r0, z1 - z0)
    dr = t / (np.cos(tilt) * np.cos(np.pi / n))  # horizontal, at the corners
    out = []
    for k in range(n):
        pts = []
        for a in (2 * np.pi * k / n, 2 * np.pi * (k + 1) / n):
            for r, z in ((r0, z0), (r1, z1)):
                for rr in (r, r - dr):
                    pts.append((rr * np.cos(a), rr * np.sin(a), z))
        out.append(np.array(pts))
    return out


def _wall(v: np.ndarray, t: float, keep="out", ring: bool = True) -> tuple:
    """Part.wall of a wall piece of thickness t: its width along the face normal whose width is
    closest to t, and that normal pointing out of the face that stays put when the piece is
    scaled (vglb.objects.shapes): keep "out" (away from the z axis: a wall's outside), "up" (a
    rim's top), "down" (a base's underside) or a direction. A steep piece (its normal nearer
    the horizontal) of a ring (ring: its corners on rays from the z axis, as _cone_wall's and
    _revolve's) moves along those rays; a flat one vertically; a steep one of no ring across."""
    from scipy.spatial import ConvexHull

    hint = {"out": np.r_[v.mean(0)[:2], 0.0], "up": np.array([0.0, 0, 1]), "down": np.array([0.0, 0, -1])}.get(
        keep, keep) if isinstance(keep, str) else np.asarray(keep, float)
    normals = ConvexHull(v).equations[:, :3]
    widths = np.ptp(v @ normals.T, axis=0)
    i = int(np.argmin(np.abs(widths - t) + 1e-6 * np.abs(normals[:, 2])))  # ties: a foot ring's radial width
    n = normals[i] * (1.0 if normals[i] @ hint >= 0 else -1.0)
    # Decided here, on the canonical shape, so that all the pieces of a ring move alike at any scale.
    way = WALL_VERTICAL if abs(n[2]) >= np.hypot(n[0], n[1]) else WALL_RAYS if ring else WALL_ACROSS
    return (float(widths[i]), *(float(x) for x in n), way, 0.0, 0.0)


def _disc(n: int, r: float, z0: float, z1: float) -> np.ndarray:
    """A flat n-gon prism of corner radius r between z0 and z1, corners at the walls' angles."""
    a = 2 * np.pi * np.arange(n) / n
    ring = np.c_[r * np.cos(a), r * np.sin(a)]
    return np.concatenate([np.c_[ring, np.full(n, z0)], np.c_[ring, np.full(n, z1)]])


# --- camera ----------------------------------------------------------------------------------

# Body mass per front area (kg/m^2): a6000 344 g / (120 x 67 mm) = 42.8; Canon 2000D 475 g /
# (129 x 101 mm) = 36.3 (the 2000D's figures are Canon's, not found in the corpora).
CAMERA_AREAL = (36.0, 43.0)
LENS_DENSITY = 1200.0        # not cited: a kit zoom (glass elements in a plastic barrel)


def camera(rng) -> ObjectShape:
    """Mirrorless to entry DSLR camera with its kit lens, lens facing -y.

    Real: Sony a6000 body 120 x 67 x 45 mm, 344 g (475 g with kit lens and strap); entry DSLRs
    ~129 x 101 x 78 mm (Canon 2000D, not cited), 14-32 oz (397-907 g) body; compacts 113-227 g.
    Body 100-130 mm wide, 60-100 mm tall, 40-75 mm deep; the body is a closed block whose mass
    per front area is that of the a6000 and the 2000D (36-43 kg/m^2); lens 20-30 mm radius,
    20-50 mm long (not cited). Mass 0.2-1.0 kg. Plastic: both bodies are composite/plastic.
    """
    w, d, h = _u(rng, 0.10, 0.13), _u(rng, 0.04, 0.075), _u(rng, 0.06, 0.10)
    lens_r, lens_l = _u(rng, 0.02, min(0.03, h / 2 - 0.004)), _u(rng, 0.02, 0.05)
    lens_x = _u(rng, -0.15, 0.15) * w
    body = [box((w / 2, d / 2, h / 2), (0, 0, h / 2))]
    hump = rng.random() < 0.7  # viewfinder hump (DSLR pentamirror / EVF)
    if hump:
        vw = _u(rng, 0.02, 0.04)
        body.append(box((vw / 2, d * 0.35, 0.008), (lens_x, 0, h + 0.008)))
    rho = _density_for(_u(rng, *CAMERA_AREAL) * w * h, body)
    parts = [Part(v, rho, material="plastic") for v in body]
    parts.append(Part(cylinder(lens_r, lens_l / 2, (lens_x, -d / 2 - lens_l / 2, h * 0.45), rot(np.pi / 2)),
                      LENS_DENSITY, (0.1, 0.1, 0.1, 1), material="plastic"))
    return ObjectShape("camera", parts, params=dict(w=w, d=d, h=h, lens_r=lens_r, lens_l=lens_l, hump=hump))


# --- cap -------------------------------------------------------------------------------------

CAP_MASS = (0.057, 0.113)       # kg, 2-4 oz
CAP_LON, CAP_LAT = 10, (0.0, np.pi / 6, np.pi / 3)  # crown: 10 panels around, bands to 60 deg, a top fan
FABRIC_LAYER = (0.15, 0.25)     # kg/m^2 per fabric layer (150-250 gsm)


def _perimeter_factor(k: float) -> float:
    """Ramanujan: an ellipse of semi-axes a, a/k has perimeter a * this."""
    return np.pi * (3 * (1 + 1 / k) - np.sqrt((3 + 1 / k) * (1 + 3 / k)))


def _on_ellipsoid(a, b, c, lat, lon):
    return np.array([a * np.cos(lat) * np.cos(lon), b * np.cos(lat) * np.sin(lon), c * np.sin(lat)])


def cap(rng) -> ObjectShape:
    """Baseball cap lying crown up, visor forward (+x).

    Real: 2-4 oz (57-113 g); crown height 2-3 in (low profile) to 3-4 in (mid) and over 4 in
    (high); head sizes 54-62 cm ('one size'); visor 6.5-8 cm long, a 1.5-2 mm plastic insert
    sandwiched in two fabric layers. Here crowns 5.5-10 cm tall over a 54-62 cm opening. Built as it is: the crown is a hollow shell 1.2-2 mm thick (not cited)
    over a half ellipsoid whose opening has the head's circumference, in 30 thin convex panels
    (10 around, two bands and a top fan), so fingertips meet a thin wall with air under it;
    the visor is a 3.1-3.6 mm slab in 6 sectors; a fabric-covered button sits on top. Mass:
    within the cited 57-113 g (larger caps heavier); the visor weighs its layers, the crown the
    rest (sweatband, closure and tapes are not modelled apart: the crown comes to 1.0-2.0 kg/m^2).
    Fabric throughout (the visor and button are fabric-covered).
    """
    circ, k = _u(rng, 0.54, 0.62), _u(rng, 1.1, 1.25)
    a = circ / _perimeter_factor(k)
    b = a / k
    h = _u(rng, 0.055, 0.10)        # crown height (2.2-3.9 in)
    t = _u(rng, 0.0012, 0.002)      # crown shell
    brim = _u(rng, 0.065, 0.08)
    insert, layer = _u(rng, 0.0015, 0.002), _u(rng, *FABRIC_LAYER)
    tv = insert + 2 * 0.0008        # visor: insert plus two fabric layers (0.8 mm each, not cited)
    # Mass within the cited range, larger caps heavier: half a random draw, half the cap's size.
    q = 0.5 * rng.random() + 0.25 * (circ - 0.54) / 0.08 + 0.25 * (h - 0.055) / 0.045
    mass = CAP_MASS[0] + q * (CAP_MASS[1] - CAP_MASS[0])

    # Crown: panels between latitude bands, each the hull of its outer and inner corners.
    lons = 2 * np.pi * np.arange(CAP_LON + 1) / CAP_LON
    crown = []
    for lat0, lat1 in zip(CAP_LAT[:-1], CAP_LAT[1:]):
        for lon0, lon1 in zip(lons[:-1], lons[1:]):
            pts = [_on_ellipsoid(a - da, b - da, h - da, lat, lon)
                   for da in (0.0, t) for lat in (lat0, lat1) for lon in (lon0, lon1)]
            crown.append(np.array(pts))
    for lon0, lon1 in zip(lons[:-1], lons[1:]):  # the top fan closes at the pole
        pts = [_on_ellipsoid(a - da, b - da, h - da, CAP_LAT[-1], lon) for da in (0.0, t) for lon in (lon0, lon1)]
        pts += [(0.0, 0.0, h), (0.0, 0.0, h - t)]
        crown.append(np.array(pts))
    # Visor: the crescent between the crown's opening and an ellipse brim further out in front,
    # tapering to nothing at the sides; its inner edge sits on the crown wall.
    visor = []
    edges = np.linspace(-np.pi / 2, np.pi / 2, 7)
    for th0, th1 in zip(edges[:-1], edges[1:]):
        inner = [((a - t) * np.cos(q), (b - t) * np.sin(q)) for q in (th0, th1)]
        outer = [((a + brim) * np.cos(q), b * np.sin(q)) for q in (th0, (th0 + th1) / 2, th1)]
        visor.append(np.array([(x, y, z) for x, y in inner + outer for z in (0.0, tv)]))
    button_r = _u(rng, 0.008, 0.01)  # not cited
    button = cylinder(button_r, 0.003, (0, 0, h + 0.001), segments=10)

    visor_mass = (insert * PLASTIC + 2 * layer) * sum(_volume(v) for v in visor) / tv
    button_mass = _volume(button) * PLASTIC
    crown_rho = _density_for(mass - visor_mass - button_mass, crown)
    # (a panel's outside faces away from the crown's centre, the origin here; the visor keeps its underside)
    parts = [Part(v, crown_rho, material="fabric", wall=_wall(v, t, v.mean(0))) for v in crown]
    parts += [Part(v, visor_mass / sum(_volume(u) for u in visor), material="fabric",
                   wall=_wall(v, tv, "down", ring=False)) for v in visor]
    parts.append(Part(button, PLASTIC, material="fabric"))
    return ObjectShape("cap", parts, params=dict(a=float(a), b=float(b), h=h, t=t, brim=brim, visor_t=tv, mass=mass))


# --- basket ----------------------------------------------------------------------------------

WICKER = WILLOW * 0.7  # woven willow: wood density times a weave fill of 0.7 (fill not cited)


def basket(rng) -> ObjectShape:
    """Small woven willow basket: an open box, sometimes with a handle arching over its length.

    Real: 24 cm across x 10 cm high (small French willow basket); 22 x 21 x 19 cm (box basket);
    30 x 19 x 11 cm (needlework basket). Here 14-30 x 12-22 cm, walls 6-18 cm high, handle
    arch 4-8 cm above the rim. Walls and base are the weave's thickness, 6-10 mm (not cited),
    in willow (420 kg/m^3) at a weave fill of 0.7 (not cited). Mass 0.08-0.7 kg (derived; no
    cited range). Wicker.
    """
    lx, ly, h = _u(rng, 0.14, 0.30), _u(rng, 0.12, 0.22), _u(rng, 0.06, 0.18)
    t = _u(rng, 0.006, 0.010)
    walls = [box((lx / 2, ly / 2, t / 2), (0, 0, t / 2))]
    for sign in (-1, 1):  # four walls, each of thickness t, outer faces on the box
        walls.append(box((t / 2, ly / 2, h / 2), (sign * (lx / 2 - t / 2), 0, h / 2)))
        walls.append(box((lx / 2, t / 2, h / 2), (0, sign * (ly / 2 - t / 2), h / 2)))
    parts = [Part(v, WICKER, material="wicker", wall=_wall(v, t, "down" if i == 0 else "out", ring=False))
             for i, v in enumerate(walls)]
    handle = rng.random() < 0.5
    if handle:  # carrying handle arching over the long axis: a rod of 8 x 12 mm
        arc_h = _u(rng, 0.04, 0.08)
        for k in range(5):
            a0, a1 = np.pi * k / 5, np.pi * (k + 1) / 5
            p0 = np.array([-(lx / 2 - t) * np.cos(a0), 0, h + arc_h * np.sin(a0)])
            p1 = np.array([-(lx / 2 - t) * np.cos(a1), 0, h + arc_h * np.sin(a1)])
            rod = np.concatenate([box((0.004, 0.006, 0.004), p0), box((0.004, 0.006, 0.004), p1)])
            parts.append(Part(rod, WICKER, material="wicker"))
    return ObjectShape("basket", parts, params=dict(lx=lx, ly=ly, h=h, t=t, handle=handle, foot=0.0, base_t=t))


# --- keyboard --------------------------------------------------------------------------------

# Mass per footprint (kg/m^2) from the two references, by height: a keyboard's mass goes with its
# key area (keys, plate, board), and a thicker board is a mechanical one.
KEYBOARD_AREAL = ((0.0109, 0.231 / (0.279 * 0.1149)), (0.039, 1.41 / (0.455 * 0.170)))


def keyboard(rng) -> ObjectShape:
    """Computer keyboard lying flat, keys up, back edge (+y) raised.

    Real: Apple Magic Keyboard 279 x 114.9 x 4.1-10.9 mm, 231 g (compact) and 419 mm, 390 g
    (with keypad); full-size boards 440-470 mm wide, 15 cm or more deep; Corsair K68 mechanical
    455 x 170 x 39 mm, 1410 g. Here 279-470 x 115-170 mm, 10.9-39 mm high: a wedge-shaped case
    under an inset key block. Mass: the references' mass per footprint, 7.2 kg/m^2 (thin) to
    18.2 kg/m^2 (39 mm mechanical), interpolated by height: 0.23-1.45 kg. ABS plastic.
    """
    lx, ly, h = _u(rng, 0.279, 0.47), _u(rng, 0.115, 0.17), _u(rng, 0.0109, 0.039)
    front = h * _u(rng, 0.45, 0.9)     # the case is lower at the front
    keys_t = min(0.008, 0.35 * h)      # key caps above the case
    inset = _u(rng, 0.005, 0.012)

    def case_top(y, extra=0.0):  # the case's sloping top at depth y
        return front - keys_t + (h - front) * (y + ly / 2) / ly + extra

    case = np.array([(x, y, z) for x in (-lx / 2, lx / 2) for y in (-ly / 2, ly / 2) for z in (0.0, case_top(y))])
    keys = np.array([(x, y, case_top(y, dz)) for x in (-lx / 2 + inset, lx / 2 - inset)
                     for y in (-ly / 2 + inset, ly / 2 - inset) for dz in (0.0, keys_t)])
    (h0, s0), (h1, s1) = KEYBOARD_AREAL
    areal = s0 + (s1 - s0) * (h - h0) / (h1 - h0)
    rho = _density_for(areal * lx * ly, [case, keys])
    parts = [Part(case, rho, material="plastic"), Part(keys, rho, (0.15, 0.15, 0.15, 1), material="plastic")]
    return ObjectShape("keyboard", parts, params=dict(lx=lx, ly=ly, h=h, front=front, inset=inset))


# --- headphones ------------------------------------------------------------------------------

EARPHONE_BAND = PLASTIC
EARPHONE_CUP = 570.0  # kg/m^3: a 270 g pair (230-310 g) less its band, over two 40 x 35 mm cups


def earphone(rng) -> ObjectShape:
    """Over-ear headphones lying flat: two ear cups joined by an arched headband.

    Real: 40-50 mm drivers; Audio-Technica ATH-M50xBT 310 g, Sony MDR-7506 230 g (not cited).
    Cups 32-45 mm in radius (a driver plus housing and pad), 25-45 mm deep; 15-19 cm between
    cup centres; the band arches 10-14 cm out from the cups' line (cup and band sizes not
    cited). Mass: the cups' density is a 270 g pair less its band over the cups' volume
    (0.14-0.45 kg; the two cited pairs weigh 230 and 310 g). Plastic housings and band.
    """
    span, cup_r, cup_t = _u(rng, 0.15, 0.19), _u(rng, 0.032, 0.045), _u(rng, 0.025, 0.045)
    band_r, band_w = _u(rng, 0.006, 0.01), _u(rng, 0.10, 0.14)
    parts = []
    for sign in (-1, 1):
        parts.append(Part(cylinder(cup_r, cup_t / 2, (sign * span / 2, 0, cup_r), rot(ry=np.pi / 2)),
                          EARPHONE_CUP, material="plastic"))
    n = 6
    for k in range(n):  # headband: capsules along a half ellipse in the xy plane
        a0, a1 = np.pi * k / n, np.pi * (k + 1) / n
        p0 = np.array([-span / 2 * np.cos(a0), band_w * np.sin(a0), band_r])
        p1 = np.array([-span / 2 * np.cos(a1), band_w * np.sin(a1), band_r])
        mid, vec = (p0 + p1) / 2, p1 - p0
        ang = np.arctan2(vec[1], vec[0])
        parts.append(Part(capsule(band_r, np.linalg.norm(vec) / 2, mid, rot(rz=ang) @ rot(ry=np.pi / 2)),
                          EARPHONE_BAND, (0.1, 0.1, 0.1, 1), material="plastic"))
    return ObjectShape("earphone", parts, params=dict(span=span, cup_r=cup_r, cup_t=cup_t, band=band_w))


# --- bottle ----------------------------------------------------------------------------------

def _bottle_clouds(r, h, neck_r, shoulder, neck) -> list[np.ndarray]:
    body_h = h - shoulder - neck
    return [cylinder(r, body_h / 2, (0, 0, body_h / 2)),
            frustum(r, neck_r, shoulder / 2, (0, 0, body_h + shoulder / 2)),
            cylinder(neck_r, neck / 2, (0, 0, h - neck / 2))]


# Full bottles, three kinds: (r, h, neck_r, shoulder, neck) ranges, the material, and a reference
# bottle (its sizes and its full mass) whose full mass over its volume as built here is the kind's
# density. PET: 500 ml water + 19 g bottle, 70 x 235 mm. Glass: 500 ml + 400 g bottle, 76 x 264 mm.
# Wine: 750 ml + 550 g bottle, 75 x 300 mm, neck ~9 cm. Shoulder and neck lengths are not cited
# except the wine bottle's neck.
BOTTLES = {
    "pet": dict(r=(0.030, 0.036), h=(0.20, 0.25), neck_r=(0.0125, 0.0175), shoulder=(0.03, 0.06),
                neck=(0.015, 0.03), material="plastic", ref=((0.035, 0.235, 0.0135, 0.05, 0.022), 0.519)),
    "glass": dict(r=(0.034, 0.0385), h=(0.23, 0.28), neck_r=(0.0125, 0.0155), shoulder=(0.03, 0.06),
                  neck=(0.05, 0.08), material="glass", ref=((0.038, 0.264, 0.014, 0.045, 0.065), 0.90)),
    "wine": dict(r=(0.0365, 0.0385), h=(0.29, 0.305), neck_r=(0.0135, 0.0155), shoulder=(0.02, 0.04),
                 neck=(0.08, 0.095), material="glass", ref=((0.0375, 0.30, 0.0145, 0.03, 0.09), 1.30)),
}
BOTTLE_FULL = {kind: mass / sum(_volume(v) for v in _bottle_clouds(*dims))
               for kind, (dims, mass) in ((k, b["ref"]) for k, b in BOTTLES.items())}


def bottle(rng) -> ObjectShape:
    """Full drink bottle, standing: PET water/soft-drink, glass beer/soft-drink, or wine bottle.

    Real: 500 ml PET 7.0 cm x 23.5 cm with its cap, 19 g empty (16 oz), ~0.52 kg full; 500 ml
    glass 7.6 x 26.4 cm, 380-420 g empty, ~0.9 kg full; 750 ml wine 7.3-7.6 x 29-30 cm, 500-600 g
    empty, 1.25-1.6 kg full, neck ~9 cm long; necks 25-35 mm across. Here PET 6.0-7.2 x 20-25 cm,
    glass 6.8-7.7 x 23-28 cm, wine 7.3-7.7 x 29-30.5 cm. Walls are not modelled: the bottle is
    full, a solid of its kind's reference density (the reference's full mass over its volume as
    built here). Mass 0.3-1.6 kg. PET is plastic; the others glass.
    """
    kind = ("pet", "glass", "wine")[int(rng.integers(3))]
    spec = BOTTLES[kind]
    r, h, neck_r, shoulder, neck = (_u(rng, *spec[k]) for k in ("r", "h", "neck_r", "shoulder", "neck"))
    clouds = _bottle_clouds(r, h, neck_r, shoulder, neck)
    colours = [None, None, (0.9, 0.9, 0.9, 1)]
    parts = [Part(v, BOTTLE_FULL[kind], c, material=spec["material"]) for v, c in zip(clouds, colours)]
    return ObjectShape("bottle", parts, params=dict(r=r, h=h, neck_r=neck_r, shoulder=shoulder, neck=neck,
                                                    glass=kind != "pet", wine=kind == "wine"))


# --- bowl ------------------------------------------------------------------------------------

BOWL_SEGMENTS = 12


def bowl(rng) -> ObjectShape:
    """Ceramic (porcelain) bowl on a foot ring: rice, cereal and soup bowls.

    Real: rice bowls 10-12 cm across x 5-6 cm deep, cereal bowls 14.6-17.8 cm, soup bowls 15-18 x
    8-10 cm; a 11.4 cm stoneware bowl weighs 482 g; ware walls 2.5-6.4 mm. Here 10-18 cm across
    and 0.38-0.58 of that tall overall (3.8-10.4 cm); wall and base 3-6 mm thick (their real
    thickness: the pieces are that thick); a foot ring 5-10 mm tall (not cited; machine-made
    ware has shallow ones), of the wall's thickness, under the base. Porcelain 2400 kg/m^3:
    0.08-0.75 kg (derived; no cited range).
    """
    r_top = _u(rng, 0.05, 0.09)
    h = 2 * r_top * _u(rng, 0.38, 0.58)  # depth by diameter: rice 12 x 6, cereal ~16 x 7, soup 16 x 9
    r_base, t, foot = r_top * _u(rng, 0.45, 0.65), _u(rng, 0.003, 0.006), _u(rng, 0.005, 0.010)
    r_foot = r_base * _u(rng, 0.8, 0.95)
    n = BOWL_SEGMENTS
    clouds = _cone_wall(n, r_foot, r_foot, 0.0, foot, t)                # foot ring
    clouds.append(_disc(n, r_base, foot, foot + t))                      # base
    clouds += _cone_wall(n, r_base, r_top, foot, h, t)                   # wall
    parts = [Part(v, CERAMIC, material="ceramic", wall=_wall(v, t, "down" if i == n else "out"))
             for i, v in enumerate(clouds)]
    return ObjectShape("bowl", parts, params=dict(r_top=r_top, r_base=r_base, h=h, t=t, foot=foot, base_t=t))


# --- cup -------------------------------------------------------------------------------------

def cup(rng) -> ObjectShape:
    """Ceramic coffee mug with a handle on +x.

    Real: 9-11.5 cm tall, 7.5-9 cm across the rim (8 oz: 2.75 x 3.15 in); walls 2.5 mm
    (porcelain) to 1/4 in (6.4 mm, mass-produced, 1 lb); porcelain mugs 250-400 g, stoneware
    494-685 g. Here 7-9.5 cm across, 8-11.5 cm tall, walls and base 3-6 mm (their real
    thickness), a C handle of 10 x 8 mm section reaching 2-3 cm out (not cited). Porcelain
    2400 kg/m^3: 0.15-0.7 kg (a small 3 mm porcelain mug weighs under the cited 250 g).
    """
    r, h, t = _u(rng, 0.035, 0.0475), _u(rng, 0.08, 0.115), _u(rng, 0.003, 0.006)
    taper = _u(rng, 0.8, 1.0)
    n = 10
    clouds = [_disc(n, r * taper, 0.0, t)] + _cone_wall(n, r * taper, r, 0.0, h, t)
    walls = len(clouds)
    # Handle: a C of three boxes on +x.
    hw, hz = _u(rng, 0.02, 0.03), _u(rng, 0.3, 0.4) * h
    hx = r + hw
    clouds += [box((hw / 2 + 0.003, 0.005, 0.004), (r + hw / 2, 0, h / 2 + hz)),
               box((hw / 2 + 0.003, 0.005, 0.004), (r + hw / 2, 0, h / 2 - hz)),
               box((0.004, 0.005, hz + 0.004), (hx, 0, h / 2))]
    parts = [Part(v, CERAMIC, material="ceramic", wall=_wall(v, t, "down" if i == 0 else "out") if i < walls else None)
             for i, v in enumerate(clouds)]
    return ObjectShape("cup", parts, params=dict(r=r, h=h, t=t, taper=taper, handle=hw, foot=0.0, base_t=t))


# --- can -------------------------------------------------------------------------------------

def _can_clouds(r, h):
    lip = 0.004
    return [cylinder(r, (h - lip) / 2, (0, 0, (h - lip) / 2), segments=18),
            cylinder(r * 0.88, lip / 2, (0, 0, h - lip / 2), segments=18)]


# Full cans: a reference can's full mass over its volume as built here.
#   Drink: 355 ml + a 15 g can, 66 x 122 mm. Food (#300): 15.22 fl oz (450 ml) at water's density
#   + a ~50 g tinplate can (not cited), 76 x 113 mm.
DRINK_FULL = (0.355 * WATER / 1000 + 0.015) / sum(_volume(v) for v in _can_clouds(0.033, 0.122))
FOOD_FULL = (0.450 * WATER / 1000 + 0.050) / sum(_volume(v) for v in _can_clouds(0.038, 0.113))


def can(rng) -> ObjectShape:
    """Full, closed can: an aluminium drink can or a tinplate (steel) food can.

    Real: the 12 oz (355 ml) drink can is 211 x 413 (68 x 122 mm; 12.27 cm tall), 15 g empty,
    ~370 g full; 500 ml cans 66.1 x 168 mm, 17-20 g. Food cans (Can Manufacturers Institute):
    8Z short 68 x 76 mm (7.93 fl oz) to #303 81 x 111 mm (16.88 fl oz). Here drink cans 64-68 mm
    x 115-168 mm, food cans 68-81 x 76-124 mm. The can wall (~0.1-0.2 mm) is not modelled: the
    can is full, a solid of the reference can's full density. Mass 0.2-0.65 kg.
    """
    food = rng.random() < 0.4
    if food:
        r, h = _u(rng, 0.034, 0.0405), _u(rng, 0.076, 0.124)
    else:
        r, h = _u(rng, 0.032, 0.034), _u(rng, 0.115, 0.168)
    rho, material = (FOOD_FULL, "steel") if food else (DRINK_FULL, "aluminium")
    body, lid = _can_clouds(r, h)
    parts = [Part(body, rho, material=material), Part(lid, rho, (0.8, 0.8, 0.82, 1), material=material)]
    return ObjectShape("can", parts, params=dict(r=r, h=h, food=food))


# --- toy vehicles ----------------------------------------------------------------------------

# Die-cast toys are thin metal shells: mass per box surface ~4.8 kg/m^2, from a 1:64 car of 41 g
# and 73.6 mm (its 28 x 21 mm section at 1:68 of a 1.92 x 1.45 m car, not cited).
TOY_AREAL = 0.041 / (2 * (0.0736 * 0.0283 + 0.0736 * 0.0213 + 0.0283 * 0.0213))


def _toy_body_density(clouds, lx, ly, h) -> float:
    return _density_for(TOY_AREAL * 2 * (lx * ly + lx * h + ly * h), clouds)


def _wheels(rng, lx, ly, wheel_r, wheel_w, inset) -> list[Part]:
    """Four wheels: hard plastic, or rubber tyres (both as real toys have)."""
    rubber = rng.random() < 0.5
    material, rho = ("rubber", RUBBER) if rubber else ("plastic", PLASTIC)
    out = []
    for sx in (-1, 1):
        for sy in (-1, 1):
            centre = (sx * (lx / 2 - inset), sy * (ly / 2 - wheel_w / 2), wheel_r)
            out.append(Part(cylinder(wheel_r, wheel_w / 2, centre, rot(np.pi / 2), segments=12), rho,
                            (0.05, 0.05, 0.05, 1), material=material))
    return out


def bus(rng) -> ObjectShape:
    """Toy (die-cast) bus, 1:76 to 1:43 scale of a real single- or double-decker.

    Real buses: 10-13.5 m long, 2.5-2.55 m wide, ~3.0 m (single deck) to 4.4 m (double deck)
    tall; tyres ~1.04 m across (295/80R22.5, not cited). Toys: 1:76 double-decker 122 x 33 x 50 mm,
    1:64 city bus 6 in long, 1:50 and 1:43 common; die-cast London buses 65-74 g. Here the real bus
    at 1:76-1:43: 13-31 cm long, 3.3-6 cm wide, 3.8-10 cm tall. Mass: a die-cast shell's mass per
    surface, 4.8 kg/m^2 (from a 1:64 car; not cited as such): 0.05-0.7 kg. Painted body taken as
    plastic (zinc alloy is not a listed material); wheels plastic or rubber.
    """
    s = 1 / _u(rng, 43, 76)
    lx, ly, h = _u(rng, 10.0, 13.5) * s, _u(rng, 2.5, 2.55) * s, _u(rng, 2.9, 4.4) * s
    wr, ww = 0.52 * s, _u(rng, 0.3, 0.6) * s
    body = [box((lx / 2, ly / 2, (h - wr) / 2), (0, 0, wr + (h - wr) / 2)),
            # Window band: a slightly proud dark strip along both sides.
            box((lx / 2 - 0.01, ly / 2 + 0.001, h * 0.12), (0, 0, h * 0.72))]
    rho = _toy_body_density(body, lx, ly, h)
    parts = [Part(body[0], rho, material="plastic"), Part(body[1], rho, (0.15, 0.2, 0.25, 1), material="plastic")]
    parts += _wheels(rng, lx, ly, wr, ww, lx * _u(rng, 0.15, 0.22))
    return ObjectShape("bus", parts, params=dict(lx=lx, ly=ly, h=h, wr=wr, scale=s))


def car(rng) -> ObjectShape:
    """Toy (die-cast) car, 1:43 to 1:24 scale of a real passenger car.

    Real: 1:43 models 8-13 cm long, 1:24 16-20 cm; a 1:64 die-cast car is 73.6 mm and 41 g (toy
    cars 24-40 g). Real cars 3.8-4.8 x 1.7-1.9 x 1.4-1.65 m, wheels 0.30-0.34 m in radius (not
    cited). Here 8.8-20 cm long, 4-7.9 cm wide, 3.3-6.9 cm tall. Mass: the die-cast shell's
    4.8 kg/m^2 of surface: 0.05-0.4 kg. Painted body taken as plastic; wheels plastic or rubber.
    """
    s = 1 / _u(rng, 24, 43)
    lx, ly, height = _u(rng, 3.8, 4.8) * s, _u(rng, 1.7, 1.9) * s, _u(rng, 1.4, 1.65) * s
    wr = _u(rng, 0.30, 0.34) * s
    z0 = wr * 0.8
    body_top = _u(rng, 0.85, 1.0) * s
    body_h, cabin_h = body_top - z0, height - body_top
    cabin_l, cabin_x = lx * _u(rng, 0.4, 0.6), lx * _u(rng, -0.1, 0.1)
    clouds = [box((lx / 2, ly / 2, body_h / 2), (0, 0, z0 + body_h / 2)),
              _cabin(cabin_l, ly * 0.85, cabin_h, (cabin_x, 0, z0 + body_h))]
    rho = _toy_body_density(clouds, lx, ly, height - z0)
    parts = [Part(clouds[0], rho, material="plastic"), Part(clouds[1], rho, (0.2, 0.25, 0.3, 1), material="plastic")]
    parts += _wheels(rng, lx, ly, wr, 0.2 * s * _u(rng, 0.9, 1.2), lx * _u(rng, 0.15, 0.2))
    return ObjectShape("car", parts, params=dict(lx=lx, ly=ly, body_h=body_h, cabin_h=cabin_h, cabin_l=cabin_l,
                                                 scale=s))


def _cabin(length, width, height, base) -> np.ndarray:
    """A trapezoidal cabin: the roof is shorter than the base along x."""
    bx, by, bz = base
    lo = np.array([[sx * length / 2, sy * width / 2, 0] for sx in (-1, 1) for sy in (-1, 1)])
    hi = np.array([[sx * length * 0.32, sy * width * 0.45, height] for sx in (-1, 1) for sy in (-1, 1)])
    return np.concatenate([lo, hi]) + np.array([bx, by, bz])


# --- knife -----------------------------------------------------------------------------------

def knife(rng) -> ObjectShape:
    """Kitchen knife lying flat: utility knife to 8 in chef's knife.

    Real: utility blades 4-7 in (10-18 cm); chef's knives typically 8 in (20 cm) x 1.5 in (3.8-4 cm),
    as slender as 2 cm; steel blade, wooden (or plastic, TPE) handle. Here blades 10-21 cm long and
    16-22 % of their length wide (1.6-4.6 cm), spines 2-2.8 mm, handles 9-13 cm x 1.6-2.4 x
    1.4-2 cm (spine and handle not cited). Steel 7800 kg/m^3, wood 700 or plastic 1040:
    0.025-0.3 kg (derived; no cited range).
    """
    blade_l = _u(rng, 0.10, 0.21)
    blade_w = blade_l * _u(rng, 0.16, 0.22)
    handle_l, handle_w, handle_h = _u(rng, 0.09, 0.13), _u(rng, 0.016, 0.024), _u(rng, 0.014, 0.02)
    blade_t = _u(rng, 0.002, 0.0028)
    wooden = rng.random() < 0.6
    # The blade tapers to a point; it lies flat, raised to the handle's mid-height.
    tip = np.array([[blade_l, blade_w * 0.1, 0], [blade_l, -blade_w * 0.1, 0]])
    base = np.array([[0, blade_w / 2, 0], [0, -blade_w / 2, 0]])
    blade = np.concatenate([base, tip])
    blade = np.concatenate([blade + [0, 0, handle_h / 2 - blade_t / 2], blade + [0, 0, handle_h / 2 + blade_t / 2]])
    parts = [Part(blade, STEEL, (0.8, 0.8, 0.82, 1), material="steel"),
             Part(box((handle_l / 2, handle_w / 2, handle_h / 2), (-handle_l / 2, 0, handle_h / 2)),
                  WOOD if wooden else PLASTIC, material="wood" if wooden else "plastic")]
    return ObjectShape("knife", parts, params=dict(blade_l=blade_l, blade_w=blade_w, handle_l=handle_l,
                                                   blade_t=blade_t, wooden=wooden))


# --- plate -----------------------------------------------------------------------------------

PLATE_SEGMENTS, PLATE_FOOT_SEGMENTS = 12, 8
PLATE_MASS = (0.45, 0.80)  # kg: 10 in porcelain 450-700 g, 27 cm 650-800 g


def _revolve(n: int, profile) -> list[np.ndarray]:
    """n convex pieces of a closed ring whose cross-section is the convex (rho, z) polygon
    `profile`: rho is the distance from the axis to the middle of each flat segment (its
    apothem), so offsets drawn in (rho, z) are the pieces' true thicknesses; corners sit at the
    walls' angles (as _cone_wall's and _disc's)."""
    c = np.cos(np.pi / n)
    out = []
    for k in range(n):
        a = (2 * np.pi * k / n, 2 * np.pi * (k + 1) / n)
        out.append(np.array([(rho / c * np.cos(t), rho / c * np.sin(t), z) for t in a for rho, z in profile]))
    return out


def plate_profile(r, h, t, foot, rim, lip, run):
    """The (rho, z) sections of a plate, outer edge at apothem r: the cavetto (the well's wall)
    and the lip, each a slab of thickness t, mitred where they meet; the well's top is at
    foot + t. Returns (well apothem, cavetto, lip)."""
    dz = t / np.cos(lip)                      # the lip's slab, measured vertically
    z_r = h - dz                              # underside at the outer edge
    rho_in, z_c = r - rim, h - dz - rim * np.tan(lip)  # the lip's underside starts here
    rho_w = rho_in - run                      # the well's edge, on the underside
    beta = np.arctan2(z_c - foot, run)        # the cavetto's slope from the horizontal
    dr = t / np.sin(beta)                     # its slab, measured horizontally
    k, m = run / (z_c - foot), np.tan(lip)
    # The mitre: where the cavetto's top line meets the lip's top line.
    p_rho = rho_in + (k * dz - dr) / (1 - k * m)
    p = (p_rho, z_c + dz + (p_rho - rho_in) * m)
    cavetto = [(rho_w, foot), (rho_w - dr, foot), p, (rho_in, z_c)]
    lip_s = [(rho_in, z_c), p, (r, h), (r, z_r)]
    return rho_w, cavetto, lip_s


def plate(rng) -> ObjectShape:
    """Porcelain plate, lunch (23 cm) to dinner (28 cm): a flat well on a foot ring, a short
    sloping wall (the cavetto) and a near-flat rim (the lip) rising slightly to the edge.

    Real: lunch plates 9 in (23 cm), dinner plates 24-28 cm (25 cm typical, 27 cm common), deep
    plates 20-22.5 cm; depth about 1 in (25 mm), up to 1.5 in (38 mm); a flat or slightly
    concave well and a rim 'from narrow to wide'; a foot ring under the well (a circular band of
    clay supporting the vessel; shallow on machine-made ware). A 10 in porcelain dinner plate
    weighs 450-700 g, a 27 cm one 650-800 g. Here 20-28 cm across and 22-38 mm tall overall; a
    lip 15-25 % of the radius wide rising 4-10 deg toward the edge, a cavetto 6-12 % of the
    radius long, a foot ring 3-6 mm tall at 70-90 % of the well's radius, all 4-5.5 mm thick
    (their real thickness; lip, cavetto, foot ring and thickness not cited), thinner where the
    drawn thickness would make the plate heavier than the heaviest cited one (800 g; 6 % of
    plates, the large thick ones). Porcelain 2400 kg/m^3: 0.34-0.8 kg (plates of 20-23 cm weigh
    less than the 450 g cited for 10 in).
    """
    r, h, t = _u(rng, 0.10, 0.14), _u(rng, 0.022, 0.038), _u(rng, 0.004, 0.0055)
    rim, lip, run = r * _u(rng, 0.15, 0.25), np.radians(_u(rng, 4.0, 10.0)), r * _u(rng, 0.06, 0.12)
    foot, q_foot = _u(rng, 0.003, 0.006), _u(rng, 0.7, 0.9)
    n, c = PLATE_SEGMENTS, np.cos(np.pi / PLATE_SEGMENTS)

    def build(t):
        rho_w, cavetto, lip_s = plate_profile(r * c, h, t, foot, rim, lip, run)
        r_foot = rho_w / c * q_foot
        clouds = _cone_wall(PLATE_FOOT_SEGMENTS, r_foot, r_foot, 0.0, foot, t)  # foot ring
        clouds.append(_disc(n, rho_w / c, foot, foot + t))                       # well
        return rho_w, r_foot, clouds + _revolve(n, cavetto) + _revolve(n, lip_s)

    rho_w, r_foot, clouds = build(t)
    for _ in range(3):  # no heavier than the heaviest cited plate: a thinner wall (the thickness is not cited)
        mass = CERAMIC * sum(_volume(v) for v in clouds)
        if mass <= PLATE_MASS[1]:
            break
        t *= PLATE_MASS[1] / mass * 0.999
        rho_w, r_foot, clouds = build(t)
    # A scaled plate keeps its walls' thickness, its underside and its lip's top (the scale's size);
    # the cavetto keeps its top face, which meets the lip's at the mitre, so the two stay joined there.
    keep = ["out"] * PLATE_FOOT_SEGMENTS + ["down"] + ["up"] * (2 * n)
    parts = [Part(v, CERAMIC, material="ceramic", wall=_wall(v, t, k)) for v, k in zip(clouds, keep)]
    return ObjectShape("plate", parts, params=dict(r=r, h=h, t=t, r_base=rho_w / c, foot=foot, r_foot=r_foot,
                                                   rim=rim, lip=float(lip), run=run))


# --- everyday kinds beyond supplement D (train-everyday only) --------------------------------

def _prism_along(p0, p1, a0: float, a1: float, n: int = 8) -> np.ndarray:
    """A convex n-gon prism (or frustum) from p0 to p1, a segment in a horizontal plane, with
    apothems (centre to flat face) a0 at p0 and a1 at p1 and a flat face down: its rings are
    centred an apothem above the plane of p0 and p1, so that face lies in that plane."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = (p1 - p0) / np.linalg.norm(p1 - p0)
    u, w = np.array([-d[1], d[0], 0.0]), np.array([0.0, 0.0, 1.0])
    angles = 2 * np.pi * np.arange(n) / n + np.pi / n - np.pi / 2  # a face spans -90 deg
    pts = []
    for p, a in ((p0, a0), (p1, a1)):
        r = a / np.cos(np.pi / n)  # corner radius
        pts += [p + a * w + r * (np.cos(t) * u + np.sin(t) * w) for t in angles]
    return np.array(pts)


APPLE_DENSITY = (700.0, 850.0)   # whole apples 0.70-0.85 g/cm^3 (air spaces 18-25 %)
BANANA_DENSITY = (980.0, 1110.0)  # banana fruit 0.98-1.11 g/cm^3 (mean 1.03)


def banana_clouds(rng) -> tuple:
    """A banana's convex pieces along a bend in the xy plane, its density, and its drawn
    parameters (fruit() documents the sizes; transport's banana is the same)."""
    length, d = _u(rng, 0.15, 0.23), _u(rng, 0.032, 0.038)
    bend = np.radians(_u(rng, 25, 45))
    n_seg = 6
    radius = length / bend  # an arc of that length and bend, in the xy plane
    angles = np.linspace(-bend / 2, bend / 2, n_seg + 1)
    pts = np.c_[radius * np.sin(angles), radius * (1 - np.cos(angles)), np.zeros(n_seg + 1)]
    # Apothems: full in the middle, a third of it at the tips.
    a = d / 2 * np.cos(np.pi / 8) * (1 - (2 / 3) * np.abs(np.linspace(-1, 1, n_seg + 1)) ** 2)
    clouds = [_prism_along(pts[k], pts[k + 1], a[k], a[k + 1]) for k in range(n_seg)]
    return clouds, _u(rng, *BANANA_DENSITY), dict(length=length, d=d, bend=float(bend))


def fruit(rng) -> ObjectShape:
    """A fruit as it lies on the table: an apple or an orange on its flattened base, or a banana
    on its side.

    Real: apples small 2.75 in (149 g), medium 2.75-3 in (182 g), large 3.25 in (223 g); whole
    apples 0.70-0.85 g/cm^3. Oranges 2 3/8 in (small, 96 g) to 3 1/16 in (large, 184 g), navel
    2 7/8 in (140 g), Florida 3 in (210 g). Bananas by USDA class 6-9 in long (81-152 g, peel
    on); a measured Grand Nain 17 cm x 3.6 cm mean diameter, 140 g; banana fruit 0.98-1.11
    g/cm^3. Here apples 7-8.3 cm across, 0.85-0.95 of that tall, with a stem; oranges 6-7.8 cm,
    0.9-1.0 of that tall; both cut flat below (their resting spot, not cited); the orange takes
    the apple's density range (no orange density found). Bananas 15-23 cm along a bend of
    25-45 deg (not cited), 3.2-3.8 cm across, tapering to the tips. Mass 0.06-0.21 kg (derived;
    the cited fruits are 81-223 g). Skin friction is an apple's (vglb.objects.materials).
    """
    kind = ("apple", "orange", "banana")[int(rng.integers(3))]
    if kind == "banana":
        clouds, rho, params = banana_clouds(rng)
        parts = [Part(v, rho, material="fruit") for v in clouds]
        return ObjectShape("fruit", parts, params=dict(kind=kind, **params))
    if kind == "apple":
        d, squash = _u(rng, 0.070, 0.083), _u(rng, 0.85, 0.95)
    else:
        d, squash = _u(rng, 0.060, 0.078), _u(rng, 0.9, 1.0)
    r, cut = d / 2, _u(rng, 0.75, 0.9)
    body = ellipsoid((r, r, r * squash), (0, 0, cut * r * squash), rings=6, segments=14, z_min=-cut)
    rho = _u(rng, *APPLE_DENSITY)
    parts = [Part(body, rho, material="fruit")]
    if kind == "apple":  # a stem: 2-3 mm thick, 1-1.5 cm (not cited), of the fruit's density
        top = (1 + cut) * r * squash
        parts.append(Part(cylinder(0.0012, 0.006, (0, 0, top + 0.004), segments=6), rho, (0.35, 0.25, 0.1, 1),
                          material="fruit"))
    return ObjectShape("fruit", parts, params=dict(kind=kind, d=d, squash=squash, cut=cut))


HAMMER_HEAD = (0.454, 0.709)  # kg: claw-hammer heads 16-25 oz
SCREWDRIVER_MASS = (0.085, 0.227)  # kg: 3-8 oz


def tool(rng) -> ObjectShape:
    """A hand tool lying flat: a claw hammer, a screwdriver or a wrench (spanner).

    Real: nail hammers 13-18 in long, heads 10-32 oz, claw hammers usually 16-25 oz; a Stanley
    20 oz rip claw is 13 1/8 in. Screwdrivers weigh 3-8 oz; shafts 3-8 mm across (PH0-PH3), a
    75 mm shaft on a '2# x 75 mm' driver. Household adjustable wrenches 6-10 in. Here hammers
    33-40 cm, heads 10-13 cm across the handle (not cited) of steel with the cited 16-25 oz
    (the head's density is that mass over its blocks), on a wooden or fibreglass (plastic)
    handle 2.4-3 cm wide (not cited); screwdrivers with 3-8 mm steel shafts 7.5-15 cm long on a
    plastic handle 2.4-3.4 cm across and 9-12 cm long (not cited), weighing the cited 3-8 oz,
    resting on the handle's end and the tip; wrenches 15-25 cm of steel bar 5-7 mm thick and
    1.4-2.4 cm wide with heads 3.5-5.5 cm across (not cited). Mass 0.085-0.93 kg.
    """
    kind = ("hammer", "screwdriver", "wrench")[int(rng.integers(3))]
    if kind == "hammer":
        length, head_l = _u(rng, 0.33, 0.40), _u(rng, 0.10, 0.13)
        head_w, head_t = _u(rng, 0.022, 0.03), _u(rng, 0.024, 0.032)
        handle_w, handle_t = _u(rng, 0.024, 0.03), _u(rng, 0.018, 0.022)
        wooden = rng.random() < 0.5
        handle = box(((length - head_w) / 2, handle_w / 2, handle_t / 2), (-head_w / 2, 0, handle_t / 2))
        head = [box((head_w / 2, head_l * 0.3, head_t / 2), (length / 2 - head_w / 2, -head_l * 0.2, head_t / 2)),
                # the claw: a thinner, tapering block on the other side of the handle
                np.concatenate([
                    box((head_w / 2, 0.001, head_t / 2), (length / 2 - head_w / 2, head_l * 0.1, head_t / 2)),
                    box((head_w * 0.35, 0.001, head_t * 0.3), (length / 2 - head_w * 0.6, head_l * 0.5, head_t * 0.3))])]
        head_rho = _density_for(_u(rng, *HAMMER_HEAD), head)
        parts = [Part(handle, WOOD if wooden else PLASTIC, material="wood" if wooden else "plastic")]
        parts += [Part(v, head_rho, (0.3, 0.3, 0.32, 1), material="steel") for v in head]
        return ObjectShape("tool", parts, params=dict(kind=kind, length=length, head_l=head_l, wooden=wooden))
    if kind == "screwdriver":
        handle_d, handle_l = _u(rng, 0.024, 0.034), _u(rng, 0.09, 0.12)
        shaft_d, shaft_l = _u(rng, 0.003, 0.008), _u(rng, 0.075, 0.15)
        length, n = handle_l + shaft_l, 8
        ha, sa = handle_d / 2 * np.cos(np.pi / n), shaft_d / 2 * np.cos(np.pi / n)
        # Coaxial handle and shaft, tilted about y so that it rests on the handle's end and the tip.
        tilt = np.arctan((ha - sa) / length)
        handle = _prism_along((0, 0, -ha), (handle_l, 0, -ha), ha, ha)
        shaft = _prism_along((handle_l, 0, -sa), (length, 0, -sa), sa, sa * 0.6)
        r = rot(ry=tilt)
        handle, shaft = handle @ r.T, shaft @ r.T
        mass = _u(rng, *SCREWDRIVER_MASS)
        shaft_mass = _volume(shaft) * STEEL
        parts = [Part(handle, _density_for(max(mass - shaft_mass, 0.3 * mass), [handle]), material="plastic"),
                 Part(shaft, STEEL, (0.75, 0.75, 0.78, 1), material="steel")]
        return ObjectShape("tool", parts, params=dict(kind=kind, length=length, handle_d=handle_d, shaft_d=shaft_d))
    length, width, t = _u(rng, 0.15, 0.25), _u(rng, 0.014, 0.024), _u(rng, 0.005, 0.007)
    head_a, head_b = _u(rng, 0.035, 0.055), _u(rng, 0.03, 0.045)
    bar = box((length / 2 - head_b / 2, width / 2, t / 2), (0, 0, t / 2))
    heads = [box((head_b / 2, head_a / 2, t * 0.6), (s * (length / 2 - head_b / 2), 0, t * 0.6)) for s in (-1, 1)]
    parts = [Part(v, STEEL, (0.7, 0.7, 0.72, 1), material="steel") for v in [bar] + heads]
    return ObjectShape("tool", parts, params=dict(kind=kind, length=length, width=width, t=t, head=head_a))


TOY_DUCK_WALL = (0.0015, 0.0025)  # m: a hollow vinyl duck's wall (not cited)
PVC = 1300.0                      # not cited: soft (plasticised) PVC is ~1.2-1.4 g/cm^3
PLUSH = (0.113, 0.454)            # kg: stuffed animals 4-16 oz
UNIT_BLOCK = ((0.027, 0.054, 0.108), (0.035, 0.070, 0.140))  # m: 1 1/16 x 2 1/8 x 4 1/4 in to 1 3/8 x 2 3/4 x 5 1/2 in


def toy(rng) -> ObjectShape:
    """A child's toy: a rubber (vinyl) bath duck, a sitting teddy bear, or a wooden unit block.

    Real: bath ducks are 'rubber or rubber-like material such as vinyl plastic' (mostly PVC),
    one about 10 cm wide; stuffed animals weigh 4-16 oz, a plush polar bear is 19 cm (polyester
    fibre filling); wooden unit blocks are 1 3/8 x 2 3/4 x 5 1/2 in (1:2:4), smaller oak ones
    1 1/16 x 2 1/8 x 4 1/4 in. Here ducks 8-12 cm long, hollow, walls 1.5-2.5 mm of soft PVC
    (1300 kg/m^3, not cited) as the hull's surface times the wall, taken as rubber for friction;
    teddies 12-22 cm tall sitting (not cited), fabric, weighing the cited 4-16 oz, larger bears
    heavier; unit blocks between the two cited sizes, hardwood (700 kg/m^3), lying on their
    largest face. Mass 0.02-0.46 kg.
    """
    kind = ("duck", "teddy", "block")[int(rng.integers(3))]
    if kind == "duck":
        length = _u(rng, 0.08, 0.12)
        bw, bh = length * _u(rng, 0.6, 0.75), length * _u(rng, 0.45, 0.55)
        hr = length * _u(rng, 0.22, 0.28)
        body = ellipsoid((length * 0.42, bw / 2, bh / 2), (-length * 0.08, 0, bh * 0.35), rings=5, segments=12,
                         z_min=-0.7)
        head = ellipsoid((hr, hr, hr), (length * 0.2, 0, bh * 0.35 + bh / 2 + hr * 0.6), rings=5, segments=10)
        beak = box((hr * 0.45, hr * 0.4, hr * 0.15), (length * 0.2 + hr * 1.2, 0, bh * 0.35 + bh / 2 + hr * 0.5))
        clouds = [body, head, beak]
        wall = _u(rng, *TOY_DUCK_WALL)
        mass = wall * PVC * sum(_hull_area(v) for v in clouds)
        rho = _density_for(mass, clouds)
        parts = [Part(body, rho, material="rubber"), Part(head, rho, material="rubber"),
                 Part(beak, rho, (0.95, 0.5, 0.1, 1), material="rubber")]
        return ObjectShape("toy", parts, params=dict(kind=kind, length=length, wall=wall))
    if kind == "teddy":
        height = _u(rng, 0.15, 0.28)
        s = height / 0.2
        body_r = np.array([0.045, 0.042, 0.055]) * s
        head_r = 0.038 * s
        body_z = body_r[2] * 0.7
        head_z = body_z + body_r[2] * 0.8 + head_r * 0.85
        clouds = [ellipsoid(body_r, (0, 0, body_z), rings=5, segments=12, z_min=-0.7),
                  ellipsoid((head_r,) * 3, (0.004 * s, 0, head_z), rings=5, segments=12),
                  ellipsoid((0.016 * s, 0.014 * s, 0.012 * s), (head_r * 0.8, 0, head_z - head_r * 0.25), rings=3,
                            segments=8)]  # muzzle
        for side in (-1, 1):
            clouds.append(ellipsoid((0.012 * s, 0.006 * s, 0.012 * s), (0, side * head_r * 0.7, head_z + head_r * 0.75),
                                    rings=3, segments=8))  # ear
            clouds.append(ellipsoid((0.04 * s, 0.02 * s, 0.02 * s), (0.045 * s, side * 0.025 * s, 0.02 * s), rings=4,
                                    segments=10, z_min=-0.99))  # leg, forward on the table
            clouds.append(ellipsoid((0.015 * s, 0.015 * s, 0.035 * s), (0.01 * s, side * (body_r[1] + 0.008 * s),
                                                                       body_z + 0.01 * s), rings=4, segments=8))  # arm
        # Mass within the cited range, larger bears heavier: half a random draw, half the size.
        q = 0.5 * rng.random() + 0.5 * (height - 0.15) / 0.13
        rho = _density_for(PLUSH[0] + q * (PLUSH[1] - PLUSH[0]), clouds)
        parts = [Part(v, rho, material="fabric") for v in clouds]
        return ObjectShape("toy", parts, params=dict(kind=kind, height=height))
    (t0, w0, l0), (t1, w1, l1) = UNIT_BLOCK
    q = rng.random()
    t, w, l = t0 + q * (t1 - t0), w0 + q * (w1 - w0), l0 + q * (l1 - l0)
    return ObjectShape("toy", [Part(box((l / 2, w / 2, t / 2), (0, 0, t / 2)), WOOD, material="wood")],
                       params=dict(kind=kind, l=l, w=w, t=t))


SHOEBOX = ((0.254, 0.152, 0.102), (0.356, 0.203, 0.152))  # m: kids' 10 x 6 x 4 in to boot 14 x 8 x 6 in
SHOEBOX_MASS = (0.082, 0.145)   # kg: empty shoeboxes 0.18-0.32 lb
CEREAL = (0.305, 0.203, 0.057)  # m: 12 x 8 x 2.25 in (2-2.5 in deep), holding 12 oz (340 g) of cereal
CARTONBOARD = (0.16, 0.6)       # kg/m^2: cartonboard grammage 160-600 g/m^2


def carton(rng) -> ObjectShape:
    """A cardboard box: an empty shoebox with its lid on, or a full cereal box standing up.

    Real: shoeboxes 10 x 6 x 4 in (kids') to 12 x 7 x 5 in (adult) and 14 x 8 x 6 in (boots);
    men's 14 x 7.5 x 5 in; an empty one weighs 0.18-0.32 lb. Cereal boxes ~12 x 8 x 2-2.5 in
    with ~12 oz (340 g) of cereal. Cartonboard is 160-600 g/m^2, 0.3-0.8 mm thick. Here
    shoeboxes between kids' and boots' sizes, walls 2 mm (shoebox board is thicker than
    cartonboard; not cited) weighing the cited 0.18-0.32 lb, under a lid of the same board
    with a skirt 2.5-4 cm deep (not cited); cereal boxes 26-33 x 17-22 x 5-6.4 cm (around the
    cited box), their cereal at the cited 340 g per the cited box's volume plus the board at
    the cited grammage. Mass 0.08-0.55 kg. Cardboard.
    """
    if rng.random() < 0.5:
        q = np.array([rng.random(), rng.random(), rng.random()])
        lx, ly, h = np.array(SHOEBOX[0]) + q * (np.array(SHOEBOX[1]) - np.array(SHOEBOX[0]))
        t, skirt, gap = 0.002, _u(rng, 0.025, 0.04), 0.001
        clouds = [box((lx / 2, ly / 2, t / 2), (0, 0, t / 2))]  # base
        for sign in (-1, 1):  # walls, up to under the lid
            clouds.append(box((t / 2, ly / 2, (h - t) / 2), (sign * (lx / 2 - t / 2), 0, (h - t) / 2)))
            clouds.append(box((lx / 2, t / 2, (h - t) / 2), (0, sign * (ly / 2 - t / 2), (h - t) / 2)))
        lid_x, lid_y = lx / 2 + gap + t, ly / 2 + gap + t  # the lid sits over the walls
        clouds.append(box((lid_x, lid_y, t / 2), (0, 0, h - t / 2)))
        for sign in (-1, 1):
            clouds.append(box((t / 2, lid_y, skirt / 2), (sign * (lid_x - t / 2), 0, h - skirt / 2)))
            clouds.append(box((lid_x, t / 2, skirt / 2), (0, sign * (lid_y - t / 2), h - skirt / 2)))
        rho = _density_for(_u(rng, *SHOEBOX_MASS), clouds)
        parts = [Part(v, rho, material="cardboard") for v in clouds]
        return ObjectShape("carton", parts, params=dict(kind="shoebox", lx=float(lx), ly=float(ly), h=float(h),
                                                       skirt=skirt))
    lx, ly, h = CEREAL[1] * _u(rng, 0.85, 1.1), CEREAL[2] * _u(rng, 0.88, 1.12), CEREAL[0] * _u(rng, 0.85, 1.08)
    cereal = 0.340 * (lx * ly * h) / float(np.prod(CEREAL))
    board = _u(rng, *CARTONBOARD) * 2 * (lx * ly + lx * h + ly * h)
    block = box((lx / 2, ly / 2, h / 2), (0, 0, h / 2))
    return ObjectShape("carton", [Part(block, _density_for(cereal + board, [block]), material="cardboard")],
                       params=dict(kind="cereal", lx=lx, ly=ly, h=h))


GENERATORS: dict[str, Callable] = {
    "camera": camera, "cap": cap, "basket": basket, "keyboard": keyboard, "earphone": earphone,
    "bottle": bottle, "bowl": bowl, "cup": cup, "can": can, "bus": bus, "car": car, "knife": knife,
    "plate": plate, "fruit": fruit, "tool": tool, "toy": toy, "carton": carton,
}
CATEGORIES = tuple(GENERATORS)
EVERYDAY_CATEGORIES = ("fruit", "tool", "toy", "carton")  # ours, in the train-everyday split only
PAPER_CATEGORIES = tuple(c for c in CATEGORIES if c not in EVERYDAY_CATEGORIES)  # supplement D's, and plates

# (min, max) of the canonical bounding box, full extents in metres (from each generator's drawn
# ranges above; the docstrings give the real sizes behind them).
SIZE_RANGES: dict[str, tuple[tuple, tuple]] = {
    "camera": ((0.10, 0.06, 0.06), (0.13, 0.125, 0.116)),
    "cap": ((0.24, 0.14, 0.058), (0.31, 0.19, 0.104)),
    "basket": ((0.14, 0.12, 0.06), (0.30, 0.22, 0.27)),
    "keyboard": ((0.279, 0.115, 0.0105), (0.47, 0.17, 0.039)),
    "earphone": ((0.175, 0.13, 0.064), (0.235, 0.20, 0.09)),
    "bottle": ((0.06, 0.06, 0.20), (0.077, 0.077, 0.305)),
    "bowl": ((0.10, 0.10, 0.038), (0.18, 0.18, 0.105)),
    "cup": ((0.09, 0.066, 0.08), (0.13, 0.095, 0.115)),
    "can": ((0.064, 0.063, 0.076), (0.081, 0.081, 0.168)),
    "bus": ((0.13, 0.034, 0.038), (0.314, 0.062, 0.103)),
    "car": ((0.088, 0.039, 0.032), (0.20, 0.08, 0.069)),
    "knife": ((0.19, 0.016, 0.014), (0.34, 0.047, 0.02)),
    "plate": ((0.20, 0.20, 0.022), (0.28, 0.28, 0.038)),
    "fruit": ((0.058, 0.03, 0.029), (0.23, 0.083, 0.083)),
    "tool": ((0.15, 0.022, 0.006), (0.40, 0.131, 0.039)),
    "toy": ((0.088, 0.049, 0.027), (0.182, 0.183, 0.218)),
    "carton": ((0.172, 0.05, 0.10), (0.363, 0.212, 0.33)),
}

# Real sizes: (min, max) full extents (x, y, z) in metres of the canonical box, per category and,
# where a generator makes several kinds of object (drink and food cans, three bottles, the
# everyday kinds), per kind; each with the real objects behind it (SOURCES cites the pages; a
# number no page gave is "not cited"). The catalogue's augmentation moves every scaled copy
# within its kind's range here (vglb.objects.catalogue.real_scale), so no copy is larger or
# smaller than the real objects; every generated shape lies within its range too.
REAL_SIZES: dict[str, dict[str, tuple[tuple, tuple, str]]] = {
    "camera": {"": ((0.10, 0.06, 0.06), (0.13, 0.125, 0.116),
                    "bodies 120 x 45 x 67 mm (a6000) to 129 x 78 x 101 mm (2000D, not cited); y adds the kit lens "
                    "(20-50 mm, not cited), z the viewfinder hump (not cited); 100 mm wide not cited")},
    "cap": {"": ((0.24, 0.14, 0.058), (0.31, 0.19, 0.104),
                 "opening of a 54-62 cm head circumference plus a 6.5-8 cm visor (x); crowns 2-4 in tall; "
                 "the opening's length/breadth 1.1-1.25 not cited")},
    "basket": {"": ((0.14, 0.12, 0.06), (0.30, 0.22, 0.27),
                    "willow baskets 22-30 x 19-24 x 10-19 cm; smaller ones (14 x 12 x 6 cm) and the handle's "
                    "arch (to 27 cm) not cited")},
    "keyboard": {"": ((0.279, 0.115, 0.0105), (0.47, 0.17, 0.039),
                      "Apple Magic Keyboard 279 x 114.9 x 10.9 mm to full-size 440-470 mm, Corsair K68 "
                      "455 x 170 x 39 mm")},
    "earphone": {"": ((0.175, 0.13, 0.064), (0.235, 0.20, 0.09),
                      "40-50 mm drivers set the cups; headband span, arch and cup depth not cited")},
    "bottle": {
        "pet": ((0.06, 0.06, 0.20), (0.072, 0.072, 0.25), "500 ml PET 70 mm x 235 mm; 60-72 x 200-250 not cited"),
        "glass": ((0.068, 0.068, 0.23), (0.077, 0.077, 0.28), "500 ml glass 76 mm x 264 mm; 68-77 x 230-280 "
                  "not cited"),
        "wine": ((0.073, 0.073, 0.29), (0.077, 0.077, 0.305), "750 ml wine 73-76 mm x 290-300 mm; 77 x 305 "
                 "not cited")},
    "bowl": {"": ((0.10, 0.10, 0.038), (0.18, 0.18, 0.105),
                  "rice bowls 10-12 cm x 5-6 cm deep, cereal 14.6-17.8 cm, soup 15-18 cm x 8-10 cm; plus a "
                  "foot ring (height not cited)")},
    "cup": {"": ((0.09, 0.066, 0.08), (0.13, 0.095, 0.115),
                 "mugs 9-11.5 cm tall, rims 7.5-9 cm (8 oz: 70 x 80 mm); x adds the handle (not cited); "
                 "7 and 9.5 cm rims and 8 cm tall not cited")},
    "can": {
        "drink": ((0.063, 0.063, 0.115), (0.068, 0.068, 0.168), "12 oz can 68 x 122 mm, 500 ml 66.1 x 168 mm; "
                  "115 mm tall not cited"),
        "food": ((0.067, 0.066, 0.076), (0.081, 0.081, 0.124), "CMI food cans 8Z short 68 x 76 mm to #303 "
                 "81 x 111 mm; 124 mm tall not cited")},
    "bus": {"": ((0.13, 0.034, 0.038), (0.314, 0.062, 0.103),
                 "buses 10-13.5 x 2.5-2.55 x 2.9-4.4 m at the cited toy scales 1:76 to 1:43 "
                 "(a 1:76 double-decker is 122 x 33 x 50 mm)")},
    "car": {"": ((0.088, 0.039, 0.032), (0.20, 0.08, 0.069),
                 "1:43 models 8-13 cm, 1:24 16-20 cm long; the real car's width and height not cited")},
    "knife": {"": ((0.19, 0.016, 0.014), (0.34, 0.047, 0.02),
                   "blades 10-21 cm (utility 4-7 in to an 8 in chef's), 2-4 cm wide; handles not cited")},
    "plate": {"": ((0.20, 0.20, 0.022), (0.28, 0.28, 0.038),
                   "deep plates 20-22.5 cm, lunch 23 cm, dinner 24-28 cm; depth about 1 in, up to 1.5 in")},
    "fruit": {
        "apple": ((0.068, 0.066, 0.064), (0.083, 0.081, 0.083), "apples 2.75-3.25 in (70-83 mm) across; "
                  "heights (squash) not cited"),
        "orange": ((0.058, 0.056, 0.048), (0.078, 0.076, 0.073), "oranges 2 3/8 to 3 1/16 in (60-78 mm); heights "
                   "not cited"),
        "banana": ((0.15, 0.03, 0.029), (0.23, 0.045, 0.036), "bananas 6-9 in long, 3.6 cm mean diameter; "
                   "3.2-3.8 cm and the bend not cited")},
    "tool": {
        "hammer": ((0.33, 0.10, 0.024), (0.40, 0.131, 0.032), "claw hammers 13-18 in (a 20 oz Stanley 13 1/8 "
                   "in); head length and sections not cited"),
        "screwdriver": ((0.165, 0.022, 0.025), (0.27, 0.032, 0.039), "shafts 3-8 mm, 75 mm and longer; handles "
                        "not cited"),
        "wrench": ((0.15, 0.035, 0.006), (0.25, 0.055, 0.0085), "adjustable wrenches 6-10 in; sections not "
                   "cited")},
    "toy": {
        "duck": ((0.085, 0.047, 0.061), (0.136, 0.088, 0.107), "a bath duck about 10 cm wide; 8-12 cm not "
                 "cited"),
        "teddy": ((0.097, 0.097, 0.116), (0.182, 0.183, 0.218), "a 19 cm plush bear; 15-28 cm not cited"),
        "block": ((0.108, 0.054, 0.027), (0.14, 0.07, 0.035), "unit blocks 4 1/4 x 2 1/8 x 1 1/16 in to "
                  "5 1/2 x 2 3/4 x 1 3/8 in")},
    "carton": {
        "shoebox": ((0.254, 0.152, 0.102), (0.362, 0.209, 0.152), "shoeboxes 10 x 6 x 4 in to 14 x 8 x 6 in, "
                    "plus the lid's 3 mm each side (not cited)"),
        "cereal": ((0.172, 0.05, 0.259), (0.224, 0.064, 0.33), "cereal boxes ~12 x 8 x 2-2.5 in (x, z; y is "
                   "its depth); 0.85-1.1 of those not cited")},
}


def size_kind(shape: ObjectShape) -> str:
    """The key of a shape's entry in REAL_SIZES[category] ("" where a category has one)."""
    p = shape.params
    if shape.category == "can":
        return "food" if p["food"] else "drink"
    if shape.category == "bottle":
        return "wine" if p["wine"] else "glass" if p["glass"] else "pet"
    return p.get("kind", "") if shape.category in ("fruit", "tool", "toy", "carton") else ""


def real_size_range(shape: ObjectShape) -> tuple[np.ndarray, np.ndarray]:
    """(min, max) full extents of the real objects `shape` stands for (REAL_SIZES)."""
    lo, hi, _ = REAL_SIZES[shape.category][size_kind(shape)]
    return np.array(lo), np.array(hi)

# (min, max) mass of the canonical shape (kg), before the catalogue's scaling (which keeps the
# density, so a scaled copy weighs its volume). Cited where SOURCES cites a mass; "derived" where
# the mass follows from cited sizes, thicknesses and densities but no page gave the mass.
MASS_RANGES: dict[str, tuple[float, float]] = {
    "camera": (0.2, 1.0),      # a6000 344 g body, 475 g with lens; DSLR bodies 397-907 g
    "cap": CAP_MASS,           # 57-113 g
    "basket": (0.08, 0.7),     # derived
    "keyboard": (0.22, 1.46),  # 231 g (Apple compact) to 1410 g (Corsair K68)
    "earphone": (0.14, 0.45),  # cited pairs 230-310 g; the rest derived
    "bottle": (0.3, 1.6),      # 0.52 kg (500 ml PET full) to 1.25-1.6 kg (750 ml wine full)
    "bowl": (0.08, 0.75),      # derived; one cited point: 482 g
    "cup": (0.15, 0.7),        # porcelain 250-400 g, stoneware 494-685 g; small thin mugs less
    "can": (0.2, 0.65),        # ~370 g (355 ml full) to ~520 g (500 ml full)
    "bus": (0.05, 0.7),        # derived; small die-cast buses 65-74 g
    "car": (0.05, 0.4),        # derived; 1:64 cars 24-41 g
    "knife": (0.025, 0.3),     # derived
    "plate": (0.3, 0.8),       # 450-700 g (10 in), 650-800 g (27 cm); smaller plates lighter (derived)
    "fruit": (0.06, 0.21),     # derived; the cited fruits are 81-223 g
    "tool": (0.085, 0.93),     # screwdrivers 3-8 oz; hammers a 16-25 oz head on a handle (derived)
    "toy": (0.025, 0.455),     # teddies 4-16 oz; ducks and blocks derived
    "carton": (0.08, 0.54),    # empty shoeboxes 0.18-0.32 lb; a cereal box's 12 oz plus its board
}


def generate(category: str, seed: int) -> ObjectShape:
    """The shape of `category` drawn from `seed`, bounding box centred at the origin."""
    if category not in GENERATORS:
        raise VglbError(f"unknown category {category!r}; choose one of: {', '.join(CATEGORIES)}")
    rng = np.random.default_rng([_category_salt(category), int(seed)])
    shape = GENERATORS[category](rng)
    shape.params["seed"] = int(seed)
    return shape.centred()


def _category_salt(category: str) -> int:
    # A stable per-category salt (Python's hash() is randomised per process).
    return int.from_bytes(category.encode(), "little") % (2**31)
